# Stereo path of the core: image preparation, disparity, the evidential stereo model.
evigrid_add_test(test_stereo_model SOURCES test_stereo_model.cpp LIBS evigrid_core TIMEOUT 600)
