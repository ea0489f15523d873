evigrid_add_test(test_latency SOURCES test_latency.cpp LIBS evigrid_latency NEEDS_CLI TIMEOUT 900)
