evigrid_add_test(test_npy SOURCES test_npy.cpp LIBS evigrid_output)
evigrid_add_test(test_render SOURCES test_render.cpp LIBS evigrid_output)
