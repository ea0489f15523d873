# evigrid_core: message types, time, geometry, BBA algebra, grids, sensor models, fusion kernels,
# global map, life-long layer, metrics. No sockets, no threads of its own, no files except
# explicit load/save functions.
add_library(evigrid_core STATIC
  grid.cpp
)
target_include_directories(evigrid_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(evigrid_core
  PUBLIC Eigen3::Eigen evigrid_opencv TBB::tbb
  PRIVATE evigrid_project_options)

# Each topic adds its sources in its own file so that the list stays explicit per topic.
foreach(part algebra laser stereo mapping metrics persistence poses)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
  endif()
endforeach()
