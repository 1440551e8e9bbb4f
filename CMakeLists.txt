cmake_minimum_required(VERSION 3.22)
project(mrtmp VERSION 0.1.0 DESCRIPTION "Multi-robot task and motion planning" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MRTMP_BUILD_TESTS "Build the unit, system and fault tests and the benchmarks" ON)
set(MRTMP_SANITIZE "" CACHE STRING "Build with a sanitizer: address, undefined or thread (empty: none)")
set_property(CACHE MRTMP_SANITIZE PROPERTY STRINGS "" address undefined thread)

# C++20 everywhere; targets that include Simbody headers drop to C++17 (Simbody 3.7's
# headers do not compile as C++20).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(MRTMP_SANITIZE)
  if(NOT MRTMP_SANITIZE MATCHES "^(address|undefined|thread)$")
    message(FATAL_ERROR "MRTMP_SANITIZE='${MRTMP_SANITIZE}': expected address, undefined or thread")
  endif()
  # -g for the reports' stacks; without variable tracking (where locals live, for a
  # debugger only), which is about a sixth of the compile time here.
  add_compile_options(-fsanitize=${MRTMP_SANITIZE} -fno-omit-frame-pointer -g)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-var-tracking)
  endif()
  add_link_options(-fsanitize=${MRTMP_SANITIZE})
  if(MRTMP_SANITIZE STREQUAL "undefined")
    # Undefined behaviour fails the program (and so the test) instead of only printing.
    add_compile_options(-fno-sanitize-recover=all)
  endif()
endif()

# libFuzzer targets (tests/fuzz) need clang; everything is built with ASan+UBSan then.
# deploy/fuzz.sh makes such a build beside the normal one.
# The replay viewer of `mrtmp view` (deploy/viewer): three.js from npm, bundled at build
# time. OFF builds without npm; `mrtmp view` then says it has no viewer.
option(MRTMP_BUILD_VIEWER "Bundle the replay viewer (needs npm and its registry)" ON)
option(MRTMP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; see deploy/fuzz.sh)" OFF)
if(MRTMP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MRTMP_FUZZ=ON needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Coverage instrumentation (fuzzer-no-link) only for what the fuzz targets run
  # (tests/CMakeLists.txt); the rest, a fifth quicker to build and to run, is sanitized only.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# OMPL 1.5 has no imported target: wrap its variables, headers as SYSTEM.
add_library(mrtmp_ompl INTERFACE)
set_target_properties(mrtmp_ompl PROPERTIES EXPORT_NAME ompl)
target_include_directories(mrtmp_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mrtmp_ompl INTERFACE ${OMPL_LIBRARIES})

# Warnings for our own code only; dependency headers come in as SYSTEM includes.
function(mrtmp_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # A unity build includes each .cpp into a batch file, and GCC then takes a class of a
    # .cpp holding a type of its anonymous namespace for one defined in a header.
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
  endif()
endfunction()

# A component library mrtmp::<alias> with public headers in include/ of the calling
# directory: mrtmp_library(<alias> SOURCES ... DEPS ...).
function(mrtmp_library alias)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(mrtmp_${alias} ${ARG_SOURCES})
  add_library(mrtmp::${alias} ALIAS mrtmp_${alias})
  set_target_properties(mrtmp_${alias} PROPERTIES EXPORT_NAME ${alias})
  target_include_directories(mrtmp_${alias} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(mrtmp_${alias} PUBLIC ${ARG_DEPS})
  mrtmp_warnings(mrtmp_${alias})
endfunction()

# An installed executable: mrtmp_executable(<name> SOURCES ... DEPS ...).
function(mrtmp_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  mrtmp_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

# A benchmark or test tool: built into build/bin, never installed.
function(mrtmp_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  mrtmp_warnings(${name})
endfunction()

# A gtest executable whose tests ctest lists one by one, labelled `quick` (the day-to-day
# tier: `ctest -L quick`; the rest is labelled `slow`); ISOLATED ones run in a private
# network namespace (deploy/run-isolated.sh): mrtmp_test(<name> [ISOLATED] SOURCES ...
# DEPS ... [TIMEOUT s]).
function(mrtmp_test name)
  cmake_parse_arguments(ARG "ISOLATED" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 60)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  # The code under test is in the libraries, built as the build type says; the tests' own
  # code compiles at -O1 in about four fifths of the time of -O3.
  if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
    target_compile_options(${name} PRIVATE -O1)
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main)
  mrtmp_warnings(${name})
  # MRTMP_TEST_SANITIZED: under a sanitizer (the libFuzzer build, MRTMP_SANITIZE) the tests
  # that draw thousands of random samples draw fewer; the other builds draw them all.
  if(MRTMP_FUZZ OR MRTMP_SANITIZE)
    target_compile_definitions(${name} PRIVATE MRTMP_TEST_SANITIZED=1)
  else()
    target_compile_definitions(${name} PRIVATE MRTMP_TEST_SANITIZED=0)
  endif()
  if(ARG_ISOLATED)
    set_target_properties(${name} PROPERTIES
      CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS quick)
endfunction()

# ---- idl/: message types generated by fastddsgen at build time, never committed ----
# topics.idl holds only constants, so fastddsgen emits no PubSubTypes for it.
set(MRTMP_IDL_TYPE_FILES common world execution allocation motion run)
set(MRTMP_IDL_OUT ${CMAKE_BINARY_DIR}/generated/mrtmp/msg)
set(idl_inputs ${CMAKE_SOURCE_DIR}/idl/topics.idl)
set(idl_sources ${MRTMP_IDL_OUT}/topics.cxx)
# The headers too: an .idl change regenerates them, and only a declared output makes ninja
# rebuild what includes them after the generation (not before it).
set(idl_headers ${MRTMP_IDL_OUT}/topics.h)
set(idl_type_sources "")
foreach(name IN LISTS MRTMP_IDL_TYPE_FILES)
  list(APPEND idl_inputs ${CMAKE_SOURCE_DIR}/idl/${name}.idl)
  list(APPEND idl_type_sources ${MRTMP_IDL_OUT}/${name}.cxx)
  list(APPEND idl_sources ${MRTMP_IDL_OUT}/${name}.cxx ${MRTMP_IDL_OUT}/${name}PubSubTypes.cxx)
  list(APPEND idl_headers ${MRTMP_IDL_OUT}/${name}.h ${MRTMP_IDL_OUT}/${name}PubSubTypes.h)
endforeach()
# -cs: case-sensitive names, so a member may be named like its type (Pose pose). The
# generated decoders are then hardened (deploy/harden_generated.pl).
add_custom_command(
  OUTPUT ${idl_sources} ${idl_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MRTMP_IDL_OUT}
  COMMAND ${FASTDDSGEN} -cs -replace -d ${MRTMP_IDL_OUT} ${idl_inputs} > ${MRTMP_IDL_OUT}/fastddsgen.log
  COMMAND perl ${CMAKE_SOURCE_DIR}/deploy/harden_generated.pl ${idl_type_sources}
  DEPENDS ${idl_inputs} ${CMAKE_SOURCE_DIR}/deploy/harden_generated.pl
  COMMENT "Generating message types from idl/*.idl with fastddsgen"
  VERBATIM)
# Every topic name of topics.idl, as a list, so that tools can check the QoS profiles of
# all of them (generated at configure time; a change of topics.idl reconfigures).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/topics.idl)
file(STRINGS ${CMAKE_SOURCE_DIR}/idl/topics.idl topic_lines REGEX "^const string [A-Z_]+ = \"[^\"]+\";")
set(MRTMP_TOPIC_LIST "")
foreach(line IN LISTS topic_lines)
  string(REGEX REPLACE "^const string [A-Z_]+ = (\"[^\"]+\");.*" "\\1" topic_name "${line}")
  string(APPEND MRTMP_TOPIC_LIST "    ${topic_name},\n")
endforeach()
file(WRITE ${MRTMP_IDL_OUT}/topic_list.h.in
  "#pragma once\n// Generated from idl/topics.idl by CMake.\nnamespace mrtmp::topic {\n"
  "inline constexpr const char* kAll[] = {\n${MRTMP_TOPIC_LIST}};\n}  // namespace mrtmp::topic\n")
configure_file(${MRTMP_IDL_OUT}/topic_list.h.in ${MRTMP_IDL_OUT}/topic_list.h COPYONLY)

add_library(mrtmp_idl ${idl_sources} ${idl_headers})
add_library(mrtmp::idl ALIAS mrtmp_idl)
set_target_properties(mrtmp_idl PROPERTIES EXPORT_NAME idl)
# Generated code is not ours to keep warning-free.
target_compile_options(mrtmp_idl PRIVATE -w)
target_include_directories(mrtmp_idl SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mrtmp_idl PUBLIC fastrtps fastcdr)
set_target_properties(mrtmp_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(MRTMP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(common)
add_subdirectory(wire)
add_subdirectory(world)
add_subdirectory(allocator)
add_subdirectory(agents)
add_subdirectory(deploy)

# The installed package: find_package(mrtmp) gives the libraries without Simbody as
# mrtmp::idl, mrtmp::common, mrtmp::wire, mrtmp::motion, mrtmp::task, mrtmp::agents and
# mrtmp::allocator (static), with their headers (deploy/mrtmpConfig.cmake.in).
set(MRTMP_EXPORTED mrtmp_ompl mrtmp_idl mrtmp_common mrtmp_wire mrtmp_motion mrtmp_task
                   mrtmp_agents mrtmp_allocator)
install(TARGETS ${MRTMP_EXPORTED} EXPORT mrtmpTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY common/include/ wire/include/ agents/include/ allocator/include/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${CMAKE_BINARY_DIR}/generated/mrtmp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
set(MRTMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/mrtmp)
install(EXPORT mrtmpTargets NAMESPACE mrtmp:: DESTINATION ${MRTMP_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(deploy/mrtmpConfig.cmake.in ${CMAKE_BINARY_DIR}/mrtmpConfig.cmake
                              INSTALL_DESTINATION ${MRTMP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/mrtmpConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/mrtmpConfig.cmake ${CMAKE_BINARY_DIR}/mrtmpConfigVersion.cmake
        DESTINATION ${MRTMP_CMAKE_DIR})

if(MRTMP_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# deploy/tsan.sh's proof that its check can fail: a program with a data race in our sources.
if(MRTMP_SANITIZE STREQUAL "thread")
  add_executable(mrtmp-tsan-canary tests/tsan/canary.cpp)
  target_link_libraries(mrtmp-tsan-canary PRIVATE mrtmp::common mrtmp::idl)
endif()
