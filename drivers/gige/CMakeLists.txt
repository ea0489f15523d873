# drivers/gige: the GigE Vision stereo driver (Aravis).
target_sources(evigrid_drivers PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/stereo_driver.cpp
)
