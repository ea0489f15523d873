# LD-MRS protocol unit tests, and client <-> emulator integration tests over loopback TCP.
evigrid_add_test(test_ldmrs_protocol SOURCES test_protocol.cpp LIBS evigrid_drivers LABELS ldmrs)
