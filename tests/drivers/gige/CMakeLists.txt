# GigE Vision stereo driver: unit tests and integration tests against Aravis fake cameras, each
# camera test inside its own network namespace (needs root; skipped otherwise).
add_library(evigrid_gige_test_support STATIC gige_test_support.cpp)
target_include_directories(evigrid_gige_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(evigrid_gige_test_support
  PUBLIC evigrid_core PkgConfig::ARAVIS GTest::gtest
  PRIVATE evigrid_project_options)

evigrid_add_test(test_gige_stereo_driver
  SOURCES test_stereo_driver.cpp
  LIBS evigrid_drivers evigrid_gige_test_support
  LABELS drivers gige
  TIMEOUT 240)

evigrid_add_test(test_gige_camera_config
  SOURCES test_camera_config.cpp
  LIBS evigrid_config
  LABELS config gige)

evigrid_add_test(test_gige_record_camera
  SOURCES test_record_camera.cpp
  LIBS evigrid_gige_test_support evigrid_opencv
  LABELS tools gige
  TIMEOUT 180
  NEEDS_CLI)
