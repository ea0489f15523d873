# drivers/replay: reading RobotCar-format logs and replaying them as one time-ordered stream.
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/robotcar_reader.cpp
)
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/replay_driver.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vo_odometry.cpp
)
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/replay_config.cpp
)
