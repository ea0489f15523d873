evigrid_add_test(test_pipeline_channel SOURCES test_channel.cpp LIBS evigrid_pipeline LABELS pipeline)
evigrid_add_test(test_time_association SOURCES test_time_association.cpp LIBS evigrid_pipeline LABELS pipeline)
evigrid_add_test(test_pipeline_graph SOURCES test_pipeline.cpp LIBS evigrid_pipeline LABELS pipeline TIMEOUT 300)
evigrid_add_test(test_replay_mapping SOURCES test_replay_mapping.cpp LIBS evigrid_run LABELS pipeline TIMEOUT 600)
# Long-running: skipped unless EVIGRID_SOAK=1 (see the file); select it with `ctest -L soak`.
evigrid_add_test(test_soak SOURCES test_soak.cpp LIBS evigrid_run LABELS soak TIMEOUT 7200)
evigrid_add_test(test_replay_cli SOURCES test_replay_cli.cpp LIBS evigrid_drivers evigrid_config LABELS pipeline TIMEOUT 600 NEEDS_CLI)
evigrid_add_test(test_pipeline_config SOURCES test_pipeline_config.cpp LIBS evigrid_config LABELS pipeline)
evigrid_add_test(test_odometry_poses SOURCES test_odometry_poses.cpp LIBS evigrid_run LABELS pipeline TIMEOUT 600)
