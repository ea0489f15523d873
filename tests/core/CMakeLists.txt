evigrid_add_test(test_grid SOURCES test_grid.cpp LIBS evigrid_core)
evigrid_add_test(test_ldmrs_geometry SOURCES test_ldmrs_geometry.cpp LIBS evigrid_core)
evigrid_add_test(test_laser_model SOURCES test_laser_model.cpp LIBS evigrid_core)
