# tools/emulator: the LD-MRS emulator as a library (tests use it as a fixture) and in the evigrid CLI.
add_library(evigrid_emulator STATIC
  ${CMAKE_CURRENT_LIST_DIR}/ldmrs_emulator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scan_source.cpp
)
target_include_directories(evigrid_emulator PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_emulator PUBLIC evigrid_drivers PRIVATE evigrid_project_options)
target_link_libraries(evigrid PRIVATE evigrid_emulator)
