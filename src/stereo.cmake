# Stereo path of the core: image preparation, disparity, the evidential stereo model.
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/stereo_prepare.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_disparity.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_block_matcher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_processor.cpp
)
