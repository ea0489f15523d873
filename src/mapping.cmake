# Sensor fusion helpers, the tiled global map with the temporal merge, the life-long layer (issue 6).
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sensor_fusion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/global_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lifelong.cpp
)
