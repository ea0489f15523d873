# Stereo chain, stage by stage at 640×480 and 1280×960, one core (issue 5, for issue 8's budget).
evigrid_add_benchmark(bench_stereo SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_stereo.cpp LIBS evigrid_core)
