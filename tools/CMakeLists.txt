# tools/: the composition root (the evigrid executable) and the config reader.
add_library(evigrid_config STATIC
  config/config_node.cpp
  config/config.cpp
  config/sections.cpp
  config/ldmrs_config.cpp
  config/camera_config.cpp
  config/can_config.cpp
  config/replay_config.cpp
  config/eval_config.cpp
  config/pipeline_config.cpp
  config/stereo_config.cpp
  config/grid_config.cpp
  config/laser_config.cpp
  config/fusion_config.cpp
  config/temporal_config.cpp
  config/lifelong_config.cpp
  config/sim_config.cpp
  config/output_config.cpp
)
target_include_directories(evigrid_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_config
  PUBLIC yaml-cpp evigrid_core evigrid_drivers evigrid_pipeline
  PRIVATE evigrid_project_options)


add_executable(evigrid
  main.cpp
  cmd_sim.cpp
  cmd_replay.cpp
  cmd_run.cpp
  cmd_record.cpp
  cmd_ldmrs_emulator.cpp
  cmd_eval.cpp
  cmd_bench.cpp
)
target_link_libraries(evigrid PRIVATE evigrid_config CLI11::CLI11 spdlog::spdlog TBB::tbb evigrid_project_options)

# The progress display and the reading pass of `evigrid replay` (helper B), also used by tools/run.
add_library(evigrid_cli_support STATIC progress.cpp replay_pass.cpp)
target_include_directories(evigrid_cli_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_cli_support PUBLIC evigrid_drivers PRIVATE evigrid_project_options)
target_link_libraries(evigrid PRIVATE evigrid_cli_support)

# Subsystems of the tools layer (the simulator, output writers, eval, bench) each keep their
# sources in tools/<part>/sources.cmake: a library of their own and/or target_sources(evigrid ...).
foreach(part sim emulator output eval bench run)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}/sources.cmake)
  endif()
endforeach()
