# tools/run: the composition of a mapping run (replay, run, bench): helper H. A library so that
# tests drive a whole run in process.
add_library(evigrid_run STATIC
  ${CMAKE_CURRENT_LIST_DIR}/mapping_session.cpp
  ${CMAKE_CURRENT_LIST_DIR}/replay_mapping.cpp
  ${CMAKE_CURRENT_LIST_DIR}/live_mapping.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_rectification.cpp
)
target_include_directories(evigrid_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_run
  PUBLIC evigrid_config evigrid_cli_support evigrid_pipeline evigrid_output evigrid_drivers spdlog::spdlog
  PRIVATE evigrid_project_options)
target_link_libraries(evigrid PRIVATE evigrid_run)
