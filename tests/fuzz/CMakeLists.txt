# libFuzzer targets, built only with EVIGRID_FUZZ=ON (the `fuzz` preset: clang-14). The code under
# test is compiled into the target itself so that it carries the fuzzer's coverage instrumentation.
if(EVIGRID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EVIGRID_FUZZ needs clang (use the fuzz preset)")
  endif()
  add_executable(fuzz_ldmrs_decoder fuzz_ldmrs_decoder.cpp ${PROJECT_SOURCE_DIR}/drivers/ldmrs/protocol.cpp)
  target_include_directories(fuzz_ldmrs_decoder PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/include)
  target_compile_options(fuzz_ldmrs_decoder PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(fuzz_ldmrs_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
  # Only core headers are used (messages.hpp, geometry.hpp): their dependencies, not evigrid_core.
  target_link_libraries(fuzz_ldmrs_decoder PRIVATE Eigen3::Eigen evigrid_opencv evigrid_warnings)
  # A short bounded run in ctest; tools/fuzz.sh runs longer.
  add_test(NAME fuzz_ldmrs_decoder_smoke
           COMMAND ${CMAKE_COMMAND} -E env ${PROJECT_SOURCE_DIR}/tools/fuzz.sh --no-build --time 20 --build-dir ${PROJECT_BINARY_DIR})
  set_tests_properties(fuzz_ldmrs_decoder_smoke PROPERTIES TIMEOUT 120 LABELS fuzz)
endif()
