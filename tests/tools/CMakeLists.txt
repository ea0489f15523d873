evigrid_add_test(test_replay_pass SOURCES test_replay_pass.cpp LIBS evigrid_cli_support)
evigrid_add_test(test_stop_target SOURCES test_stop_target.cpp LABELS tools)
evigrid_add_test(test_e2e_sim SOURCES test_e2e_sim.cpp LABELS e2e NEEDS_CLI TIMEOUT 600)
# `evigrid run` against the LD-MRS emulator and two Aravis fake cameras (network namespace, root).
evigrid_add_test(test_run_live SOURCES test_run_live.cpp
  LIBS evigrid_gige_test_support evigrid_emulator evigrid_output evigrid_opencv
  LABELS e2e gige TIMEOUT 300 NEEDS_CLI)
