# drivers/ldmrs: the SICK LD-MRS Ethernet driver (protocol encode/decode, time mapping, client thread).
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cpp
)
