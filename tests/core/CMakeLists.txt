evigrid_add_test(test_grid SOURCES test_grid.cpp LIBS evigrid_core)
