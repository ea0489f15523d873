# evigrid_pipeline: slot pool, rings, flow-graph nodes, time association, latency probes; the
# graph wiring lives in one file. Drives drivers only through the publisher interface.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/sources.cmake)
else()
  add_library(evigrid_pipeline INTERFACE)
  target_link_libraries(evigrid_pipeline INTERFACE evigrid_core TBB::tbb Boost::headers spdlog::spdlog)
endif()
