# drivers/ldmrs: the SICK LD-MRS Ethernet driver (protocol encode/decode, TCP, time mapping, client thread).
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/tcp.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/time_mapper.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/client.cpp
)
