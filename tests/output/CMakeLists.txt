evigrid_add_test(test_npy SOURCES test_npy.cpp LIBS evigrid_output)
