# Stereo path of the core: image preparation, disparity, the evidential stereo model.
evigrid_add_test(test_stereo_model SOURCES test_stereo_model.cpp LIBS evigrid_core TIMEOUT 600)
evigrid_add_test(test_stereo_knobs SOURCES test_stereo_knobs.cpp LIBS evigrid_core TIMEOUT 600)
evigrid_add_test(test_stereo_rectify SOURCES test_stereo_rectify.cpp LIBS evigrid_core)
evigrid_add_test(test_stereo_config SOURCES test_stereo_config.cpp LIBS evigrid_config)
evigrid_add_test(test_stereo_debug SOURCES test_stereo_debug.cpp LIBS evigrid_output)
evigrid_add_test(test_stereo_sim SOURCES test_stereo_sim.cpp LIBS evigrid_sim TIMEOUT 600)
evigrid_add_test(test_stereo_block_matcher SOURCES test_stereo_block_matcher.cpp LIBS evigrid_sim TIMEOUT 600)
