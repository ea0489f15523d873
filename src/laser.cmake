# The evidential laser model (issue 4, item 5).
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/local_grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_model.cpp
)
