# Multi-process, system and fault-injection tests, and benchmarks (bench/).
# Every test here runs inside a private network namespace with only lo up
# (deploy/run-isolated.sh) and on a DDS domain of its own, so tests may run in parallel
# and nothing can leave the machine.
set(MRTMP_ISOLATE ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh)

add_executable(system_test
  system/bad_input_test.cpp
  system/hand_started_test.cpp
  system/launcher_test.cpp
  system/network_test.cpp
  system/test_support.cpp)
target_link_libraries(system_test PRIVATE mrtmp::deploy nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(system_test PRIVATE
  MRTMP_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  MRTMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mrtmp_warnings(system_test)
add_dependencies(system_test mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
set_target_properties(system_test PROPERTIES CROSSCOMPILING_EMULATOR ${MRTMP_ISOLATE})
gtest_discover_tests(system_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
