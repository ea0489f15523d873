# Tests mirror the tree. evigrid_add_test(NAME SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
include(GoogleTest)

# Tests see two compile definitions: EVIGRID_SOURCE_DIR (the checkout, for config/ and fixtures)
# and EVIGRID_CLI (the built evigrid executable; NEEDS_CLI makes the test depend on it).
# Every test binary's main (tests/test_main.cpp): the tests run in a private temporary folder,
# removed when they pass.
add_library(evigrid_test_main STATIC test_main.cpp)
target_link_libraries(evigrid_test_main PUBLIC GTest::gtest PRIVATE evigrid_project_options)

function(evigrid_add_test name)
  cmake_parse_arguments(T "NEEDS_CLI" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock evigrid_test_main evigrid_project_options)
  target_compile_definitions(${name} PRIVATE
    EVIGRID_SOURCE_DIR="${PROJECT_SOURCE_DIR}" EVIGRID_CLI="$<TARGET_FILE:evigrid>")
  if(T_NEEDS_CLI)
    add_dependencies(${name} evigrid)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  set(props TIMEOUT ${T_TIMEOUT})
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES ${props})
endfunction()

# Each area keeps its own tests/<area>/CMakeLists.txt.
foreach(area core stereo config drivers/common drivers/ldmrs drivers/can drivers/gige drivers/replay drivers/record
             pipeline tools sim output eval bench fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
