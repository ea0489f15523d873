# libFuzzer targets, built only with EVIGRID_FUZZ=ON (the `fuzz` preset: clang-14). The LD-MRS decoder
# is compiled into its target; the others link the evigrid libraries, which that build instruments
# for the fuzzer (top-level CMakeLists.txt). tools/fuzz.sh runs them; ctest runs each briefly.
if(EVIGRID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EVIGRID_FUZZ needs clang (use the fuzz preset)")
  endif()
  set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_executable(fuzz_ldmrs_decoder fuzz_ldmrs_decoder.cpp ${PROJECT_SOURCE_DIR}/drivers/ldmrs/protocol.cpp)
  target_include_directories(fuzz_ldmrs_decoder PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
  # Only core headers are used (messages.hpp, geometry.hpp): their dependencies, not evigrid_core.
  target_link_libraries(fuzz_ldmrs_decoder PRIVATE Eigen3::Eigen evigrid_opencv evigrid_warnings)

  add_executable(fuzz_map_load fuzz_map_load.cpp)
  target_include_directories(fuzz_map_load PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_map_load PRIVATE evigrid_core evigrid_warnings)

  add_executable(fuzz_candump fuzz_candump.cpp)
  target_link_libraries(fuzz_candump PRIVATE evigrid_drivers evigrid_warnings)

  add_executable(fuzz_robotcar_log fuzz_robotcar_log.cpp)
  target_link_libraries(fuzz_robotcar_log PRIVATE evigrid_drivers evigrid_warnings)

  add_executable(fuzz_config fuzz_config.cpp)
  target_link_libraries(fuzz_config PRIVATE evigrid_config evigrid_warnings)

  foreach(target fuzz_ldmrs_decoder fuzz_map_load fuzz_candump fuzz_robotcar_log fuzz_config)
    target_compile_options(${target} PRIVATE ${fuzz_flags})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
    # A short bounded run in ctest; tools/fuzz.sh runs longer.
    add_test(NAME ${target}_smoke
             COMMAND ${CMAKE_COMMAND} -E env ${PROJECT_SOURCE_DIR}/tools/fuzz.sh --no-build --time 20
                     --target ${target} --build-dir ${PROJECT_BINARY_DIR})
    set_tests_properties(${target}_smoke PROPERTIES TIMEOUT 120 LABELS fuzz)
  endforeach()
endif()
