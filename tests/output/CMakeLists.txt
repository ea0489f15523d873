evigrid_add_test(test_npy SOURCES test_npy.cpp LIBS evigrid_output)
evigrid_add_test(test_render SOURCES test_render.cpp LIBS evigrid_output)
evigrid_add_test(test_frame_outputs SOURCES test_frame_outputs.cpp LIBS evigrid_output)
evigrid_add_test(test_outputs_cli SOURCES test_outputs_cli.cpp LIBS evigrid_output LABELS output TIMEOUT 900 NEEDS_CLI)
