# BBA algebra, the grid fusion kernels and the grid quality reduction (issue 2).
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bba.cpp
)
