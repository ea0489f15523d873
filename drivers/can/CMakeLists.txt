# drivers/can: SocketCAN reader, candump-log reader, signal decoding, LD-MRS CAN frames.
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/signal.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/ldmrs_can.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/frame_handler.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/candump_log.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/socketcan_driver.cpp
)
