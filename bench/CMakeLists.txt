# Google Benchmark suites, one executable per area; `bench_all` builds and runs them all.
function(evigrid_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main evigrid_project_options)
  set_property(GLOBAL APPEND PROPERTY EVIGRID_BENCHMARKS ${name})
endfunction()

foreach(part fusion laser stereo pipeline replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${part}.cmake)
  endif()
endforeach()

get_property(all_benchmarks GLOBAL PROPERTY EVIGRID_BENCHMARKS)
set(run_cmds)
foreach(b ${all_benchmarks})
  list(APPEND run_cmds COMMAND $<TARGET_FILE:${b}> --benchmark_min_time=0.2)
endforeach()
if(all_benchmarks)
  add_custom_target(bench_all ${run_cmds} DEPENDS ${all_benchmarks} USES_TERMINAL
                    COMMENT "Running every Google Benchmark suite")
endif()
