# tools/output: files a run writes for the user (rasters, geometry, images). A library so that
# tests can read and check what the executable writes. Add your files to the list.
add_library(evigrid_output STATIC
  ${CMAKE_CURRENT_LIST_DIR}/npy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/raster_geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render.cpp
)
target_include_directories(evigrid_output PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_output PUBLIC evigrid_core evigrid_drivers spdlog::spdlog PRIVATE evigrid_project_options)
target_link_libraries(evigrid PRIVATE evigrid_output)

# The map a run writes (OUT/map/, OUT/trajectory.csv): helper H.
target_sources(evigrid_output PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/map_writer.cpp
)
target_link_libraries(evigrid_output PUBLIC evigrid_pipeline)

# Frame images, video, final map images, metrics.csv and plots, periodic map saving: helper I.
target_sources(evigrid_output PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/frame_images.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/metrics.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_outputs.cpp
)

# Stereo debug images (the seed's Fig. 3) for `evigrid replay --debug-stereo`: helper G.
target_sources(evigrid_output PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/stereo_debug.cpp
)

# OUT/run.yaml and OUT/config.yaml: what made an output folder.
target_sources(evigrid_output PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/run_manifest.cpp
)
