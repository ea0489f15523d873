evigrid_add_test(test_sim_sensors SOURCES test_sim_sensors.cpp LIBS evigrid_sim LABELS sim)
evigrid_add_test(test_sim_log SOURCES test_sim_log.cpp LIBS evigrid_sim evigrid_output LABELS sim TIMEOUT 600)
evigrid_add_test(test_sim_config SOURCES test_sim_config.cpp LIBS evigrid_sim evigrid_config LABELS sim)
evigrid_add_test(test_sim_cli SOURCES test_sim_cli.cpp LABELS sim NEEDS_CLI TIMEOUT 300)
