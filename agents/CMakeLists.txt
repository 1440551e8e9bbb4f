# agents/: one robot's agent.
#   mrtmp::agents  an agent's knowledge of the world and its obstacle selection (no DDS)
#   mrtmp::motion  the motion layer: kinematics-based IK, side grasps, FCL collision
#                  checking, OMPL planning, time parameterisation (no DDS)
#   mrtmp::task    task planning: AND/OR graphs, their domain files, the network (no
#                  geometry, no DDS)
#   mrtmp-agent    the agent process
mrtmp_library(motion
  SOURCES src/motion/collision_checker.cpp src/motion/fcl_checker.cpp src/motion/grasp.cpp
          src/motion/ik.cpp src/motion/planner.cpp src/motion/primitives.cpp src/motion/trajectory.cpp
  DEPS mrtmp::common fcl mrtmp_ompl)
mrtmp_library(task SOURCES src/task/and_or_graph.cpp DEPS mrtmp::common)
# Obstacle selection (paper sec. 3.1) uses the motion layer's IK and collision checks; the
# TMP loop joins task and motion planning.
mrtmp_library(agents
  SOURCES src/world_view.cpp src/obstacle_selection.cpp src/motion_layer.cpp src/tmp_loop.cpp
          src/task_book.cpp src/feasibility_oracle.cpp
  DEPS mrtmp::common mrtmp::motion mrtmp::task)
mrtmp_executable(mrtmp-agent SOURCES src/main.cpp src/agent_node.cpp DEPS mrtmp::agents mrtmp::idl)

if(MRTMP_BUILD_TESTS)
  mrtmp_test(agents_test SOURCES test/world_view_test.cpp test/obstacle_selection_test.cpp
    test/task_book_test.cpp test/feasibility_oracle_test.cpp DEPS mrtmp::agents)
  mrtmp_test(task_test SOURCES test/task/and_or_graph_test.cpp DEPS mrtmp::task)
  mrtmp_test(motion_test SOURCES test/motion/fcl_checker_test.cpp test/motion/ik_grasp_test.cpp
    test/motion/planner_test.cpp test/motion/primitives_test.cpp
    DEPS mrtmp::motion)
endif()
