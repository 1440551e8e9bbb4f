# mrtmp::agents: an agent's knowledge of the world (no DDS). The motion-planning
# (OMPL/FCL) and task-planning (AND/OR graph) libraries join here as their own targets.
# mrtmp-agent: the agent process.
mrtmp_library(agents SOURCES src/world_view.cpp DEPS mrtmp::common)
mrtmp_executable(mrtmp-agent SOURCES src/main.cpp src/agent_node.cpp DEPS mrtmp::agents mrtmp::idl)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(agents_test SOURCES test/world_view_test.cpp DEPS mrtmp::agents)
endif()
