# agents/: one robot's agent.
#   mrtmp::agents  an agent's knowledge of the world and its obstacle selection (no DDS)
#   mrtmp::motion  the motion layer: kinematics-based IK, side grasps, FCL collision
#                  checking, OMPL planning, time parameterisation (no DDS)
#   The task-planning (AND/OR graph) library joins here as its own target.
#   mrtmp-agent    the agent process
mrtmp_library(motion
  SOURCES src/motion/collision_checker.cpp src/motion/fcl_checker.cpp src/motion/grasp.cpp
          src/motion/ik.cpp src/motion/planner.cpp src/motion/primitives.cpp src/motion/trajectory.cpp
  DEPS mrtmp::common fcl mrtmp_ompl)
# Obstacle selection (paper sec. 3.1) uses the motion layer's IK and collision checks.
mrtmp_library(agents SOURCES src/world_view.cpp src/obstacle_selection.cpp DEPS mrtmp::common mrtmp::motion)
mrtmp_executable(mrtmp-agent SOURCES src/main.cpp src/agent_node.cpp DEPS mrtmp::agents mrtmp::idl)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(agents_test SOURCES test/world_view_test.cpp test/obstacle_selection_test.cpp DEPS mrtmp::agents)
  mrtmp_test(motion_test SOURCES test/motion/fcl_checker_test.cpp test/motion/ik_grasp_test.cpp
    test/motion/planner_test.cpp test/motion/primitives_test.cpp
    DEPS mrtmp::motion)
endif()
