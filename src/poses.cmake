# Poses: INS fixes to interpolated world poses (issue 3).
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/pose_track.cpp
)
