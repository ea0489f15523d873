evigrid_add_test(test_can SOURCES test_can.cpp LIBS evigrid_drivers)
