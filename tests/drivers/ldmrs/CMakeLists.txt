# LD-MRS protocol unit tests, and client <-> emulator integration tests over loopback TCP.
evigrid_add_test(test_ldmrs_protocol SOURCES test_protocol.cpp LIBS evigrid_drivers LABELS ldmrs)
evigrid_add_test(test_ldmrs_time_mapper SOURCES test_time_mapper.cpp LIBS evigrid_drivers LABELS ldmrs)
evigrid_add_test(test_ldmrs_client SOURCES test_client.cpp LIBS evigrid_emulator LABELS ldmrs TIMEOUT 300)
evigrid_add_test(test_ldmrs_config SOURCES test_ldmrs_config.cpp LIBS evigrid_config LABELS ldmrs)
evigrid_add_test(test_ldmrs_record SOURCES test_record.cpp LIBS evigrid_emulator LABELS ldmrs NEEDS_CLI TIMEOUT 300)
