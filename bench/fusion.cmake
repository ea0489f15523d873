# Fusion kernel and grid quality reduction, per SIMD path, against a plain memory copy (issue 2).
evigrid_add_benchmark(bench_fusion SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_fusion.cpp LIBS evigrid_core)
