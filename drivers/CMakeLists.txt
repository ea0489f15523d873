# evigrid_drivers: one folder per source; each turns bytes into core message types.
# libpng (Debian libpng-dev): the replay reader decodes stereo PNGs straight into slot buffers.
find_package(PNG REQUIRED)
add_library(evigrid_drivers STATIC common/distortion_lut.cpp common/driver_log.cpp common/png_encode.cpp common/text_fields.cpp)
target_include_directories(evigrid_drivers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_drivers
  PUBLIC evigrid_core spdlog::spdlog Boost::headers Threads::Threads PkgConfig::ARAVIS
  PRIVATE evigrid_project_options PNG::PNG)

foreach(part ldmrs gige can replay record)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
