bigrasp_add_test(test_robot_setup
  THREADED "CollisionSetupTest.DeterministicForAnyThreadCount"  # TBB self-collision sampling
  SOURCES arm_finder_test.cc collision_setup_test.cc hand_analysis_test.cc profile_draft_test.cc srdf_test.cc
          robot_init_cli_test.cc robot_classes_test.cc
  LIBS bigrasp_robot_setup bigrasp_grasp bigrasp_collision bigrasp_kinematics TBB::tbb)
add_dependencies(test_robot_setup bigrasp)  # robot_init_cli_test runs the CLI
bigrasp_add_test(test_robot_check THREADED "RobotCheck.BundledArmar3Passes" SOURCES robot_check_test.cc
  LIBS bigrasp_robot_setup bigrasp_planner bigrasp_grasp)
