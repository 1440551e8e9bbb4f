# Unit tests of mrtmp::common. Tests that create DDS participants run inside a private
# network namespace with only lo up (deploy/run-isolated.sh), so nothing can leak.
set(MRTMP_ISOLATE ${PROJECT_SOURCE_DIR}/deploy/run-isolated.sh)

add_executable(common_test
  geometry_test.cpp
  process_test.cpp
  robot_description_test.cpp
  scene_generator_test.cpp
  scene_test.cpp)
target_link_libraries(common_test PRIVATE mrtmp::common GTest::gtest_main)
target_compile_definitions(common_test PRIVATE
  MRTMP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
mrtmp_warnings(common_test)
gtest_discover_tests(common_test DISCOVERY_TIMEOUT 60)

add_executable(common_dds_test dds_test.cpp)
target_link_libraries(common_dds_test PRIVATE mrtmp::common mrtmp::idl GTest::gtest_main)
mrtmp_warnings(common_dds_test)
set_target_properties(common_dds_test PROPERTIES CROSSCOMPILING_EMULATOR ${MRTMP_ISOLATE})
gtest_discover_tests(common_dds_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# The Panda description must satisfy urdfdom's own checker.
find_program(CHECK_URDF check_urdf REQUIRED)
add_test(NAME panda_urdf_check_urdf
  COMMAND ${CHECK_URDF} ${PROJECT_SOURCE_DIR}/deploy/robots/panda.urdf)
