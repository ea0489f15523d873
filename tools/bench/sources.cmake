# tools/bench: `evigrid bench` — the latency probe, report formats, and the counting operator new
# of the evigrid executable (allocations per frame).
add_library(evigrid_latency STATIC ${CMAKE_CURRENT_LIST_DIR}/latency.cpp)
target_include_directories(evigrid_latency PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_latency PUBLIC evigrid_pipeline PRIVATE evigrid_project_options)
target_sources(evigrid PRIVATE ${CMAKE_CURRENT_LIST_DIR}/alloc_count.cpp)
target_link_libraries(evigrid PRIVATE evigrid_latency)
