# tools/sim: the simulator (scene, LD-MRS and stereo simulation, log + ground-truth writer).
# A library so that tests, the LD-MRS emulator and benchmarks can build scenes and sensor data.
add_library(evigrid_sim STATIC
  ${CMAKE_CURRENT_LIST_DIR}/scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/textures.cpp
  ${CMAKE_CURRENT_LIST_DIR}/lidar.cpp
  ${CMAKE_CURRENT_LIST_DIR}/camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/truth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulate.cpp
)
target_include_directories(evigrid_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_sim PUBLIC evigrid_core evigrid_drivers evigrid_output TBB::tbb PRIVATE evigrid_project_options)
# The config reader validates sim.scenario against scenario_names().
target_link_libraries(evigrid_config PUBLIC evigrid_sim)
target_link_libraries(evigrid PRIVATE evigrid_sim)
