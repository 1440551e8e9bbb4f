# Unit tests of mrtmp::common. Tests that create DDS participants run inside a private
# network namespace with only lo up (deploy/run-isolated.sh), so nothing can leak.
mrtmp_test(common_test
  SOURCES domain_lock_test.cpp geometry_test.cpp joint_spline_test.cpp journal_test.cpp process_test.cpp robot_description_test.cpp robot_model_test.cpp
          scene_generator_test.cpp scene_test.cpp trace_test.cpp
  DEPS mrtmp::common)
target_compile_definitions(common_test PRIVATE MRTMP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

mrtmp_test(common_dds_test ISOLATED SOURCES dds_test.cpp DEPS mrtmp::common mrtmp::idl)

# Every robot description must satisfy urdfdom's own checker.
find_program(CHECK_URDF check_urdf REQUIRED)
foreach(robot panda ur5e)
  add_test(NAME ${robot}_urdf_check_urdf
    COMMAND ${CHECK_URDF} ${PROJECT_SOURCE_DIR}/deploy/robots/${robot}.urdf)
  set_tests_properties(${robot}_urdf_check_urdf PROPERTIES LABELS quick)
endforeach()
