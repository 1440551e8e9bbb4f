# mrtmp::agents: an agent's knowledge of the world (no DDS). The motion-planning
# (OMPL/FCL) and task-planning (AND/OR graph) libraries join here as their own targets.
# mrtmp-agent: the agent process.
add_library(mrtmp_agents src/world_view.cpp)
add_library(mrtmp::agents ALIAS mrtmp_agents)
target_include_directories(mrtmp_agents PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mrtmp_agents PUBLIC mrtmp::common)
mrtmp_warnings(mrtmp_agents)

add_executable(mrtmp-agent src/main.cpp src/agent_node.cpp)
target_link_libraries(mrtmp-agent PRIVATE mrtmp::agents mrtmp::idl)
mrtmp_warnings(mrtmp-agent)
install(TARGETS mrtmp-agent RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(MRTMP_BUILD_TESTS)
  add_executable(agents_test test/world_view_test.cpp)
  target_link_libraries(agents_test PRIVATE mrtmp::agents GTest::gtest_main)
  mrtmp_warnings(agents_test)
  gtest_discover_tests(agents_test DISCOVERY_TIMEOUT 60)
endif()
