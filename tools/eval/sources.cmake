# tools/eval: scoring a run against the simulator's ground truth (evigrid eval).
add_library(evigrid_eval STATIC ${CMAKE_CURRENT_LIST_DIR}/eval.cpp)
target_include_directories(evigrid_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_eval PUBLIC evigrid_output evigrid_opencv spdlog::spdlog PRIVATE evigrid_project_options)
target_link_libraries(evigrid PRIVATE evigrid_eval)
