# evigrid_pipeline sources (included by pipeline/CMakeLists.txt).
add_library(evigrid_pipeline STATIC
  ${CMAKE_CURRENT_LIST_DIR}/time_association.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/graph.cpp
  ${CMAKE_CURRENT_LIST_DIR}/core_stages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dead_reckoning.cpp
)
target_include_directories(evigrid_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_pipeline
  PUBLIC evigrid_core TBB::tbb Boost::headers spdlog::spdlog Threads::Threads
  PRIVATE evigrid_project_options)
