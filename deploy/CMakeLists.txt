# deploy/: how the roles are launched. mrtmp::deploy (the supervisor and the launcher,
# no DDS), the `mrtmp` executable, QoS profiles, robot descriptions, scenes and scripts.
mrtmp_library(deploy SOURCES src/deployment.cpp src/launcher.cpp src/supervisor.cpp DEPS mrtmp::common)
# mrtmp::idl only for the list of topic names, to check their QoS profiles before a run.
target_link_libraries(mrtmp_deploy PRIVATE mrtmp::idl)

# add-targets is a DDS client of the allocator.
mrtmp_executable(mrtmp SOURCES src/main.cpp src/add_targets.cpp DEPS mrtmp::deploy mrtmp::idl)
# The launcher starts the roles from its own directory.
add_dependencies(mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)

install(DIRECTORY hosts qos robots scenes security DESTINATION ${CMAKE_INSTALL_DATADIR}/mrtmp
        USE_SOURCE_PERMISSIONS)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(deploy_test SOURCES test/supervisor_test.cpp test/deployment_test.cpp DEPS mrtmp::deploy)
endif()
