evigrid_add_test(test_replay_pass SOURCES test_replay_pass.cpp LIBS evigrid_cli_support)
evigrid_add_test(test_e2e_sim SOURCES test_e2e_sim.cpp LABELS e2e NEEDS_CLI TIMEOUT 600)
