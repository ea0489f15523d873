# drivers/record: writing RobotCar-format log folders (the simulator and `evigrid record`).
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/robotcar_writer.cpp
)
