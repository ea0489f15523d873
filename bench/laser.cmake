# Laser grid build per scan and the whole laser branch (ray casting, fusion, temporal merge,
# life-long update) on a 400×400 local grid (issue 4, for issue 8's 2 ms budget).
evigrid_add_benchmark(bench_laser SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_laser.cpp LIBS evigrid_core)
