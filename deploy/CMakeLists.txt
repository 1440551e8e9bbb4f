# deploy/: how the roles are launched. mrtmp::deploy (the supervisor and the launcher,
# no DDS), the `mrtmp` executable, QoS profiles, robot descriptions, scenes and scripts.
add_library(mrtmp_deploy src/launcher.cpp src/supervisor.cpp)
add_library(mrtmp::deploy ALIAS mrtmp_deploy)
target_include_directories(mrtmp_deploy PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# mrtmp::idl only for the list of topic names, to check their QoS profiles before a run.
target_link_libraries(mrtmp_deploy PUBLIC mrtmp::common PRIVATE mrtmp::idl)
mrtmp_warnings(mrtmp_deploy)

add_executable(mrtmp src/main.cpp)
target_link_libraries(mrtmp PRIVATE mrtmp::deploy)
mrtmp_warnings(mrtmp)
# The launcher starts the roles from its own directory.
add_dependencies(mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)

install(TARGETS mrtmp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY qos robots scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/mrtmp)

if(MRTMP_BUILD_TESTS)
  add_executable(deploy_test test/supervisor_test.cpp)
  target_link_libraries(deploy_test PRIVATE mrtmp::deploy GTest::gtest_main)
  mrtmp_warnings(deploy_test)
  gtest_discover_tests(deploy_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
endif()
