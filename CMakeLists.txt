# evigrid: evidential occupancy grids from a SICK LD-MRS and a stereo camera.
# One static library per layer (core, drivers, pipeline), the evigrid executable, tests, benchmarks.
cmake_minimum_required(VERSION 3.25)
project(evigrid VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(EVIGRID_ASAN "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EVIGRID_TSAN "Build with ThreadSanitizer" OFF)
option(EVIGRID_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(EVIGRID_BUILD_TESTS "Build the test suite" ON)
option(EVIGRID_BUILD_BENCH "Build the benchmarks" ON)

if(EVIGRID_ASAN AND EVIGRID_TSAN)
  message(FATAL_ERROR "EVIGRID_ASAN and EVIGRID_TSAN cannot be combined")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(TBB REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

# OpenCV's imported targets do not mark their headers SYSTEM; do it so that
# -Wdeprecated-enum-enum-conversion from OpenCV 4.6 under C++20 does not drown our warnings.
add_library(evigrid_opencv INTERFACE)
target_include_directories(evigrid_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(evigrid_opencv INTERFACE ${OpenCV_LIBS})

# Warnings and sanitizers, applied per target (no directory-wide flags).
add_library(evigrid_warnings INTERFACE)
target_compile_options(evigrid_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local -Wno-psabi>)
add_library(evigrid_sanitizers INTERFACE)
if(EVIGRID_ASAN)
  # Every UBSan finding stops the process, except `vptr`, which is recoverable so that
  # tests/ubsan.supp can suppress the one in oneTBB's own header (ctest preset asan sets
  # UBSAN_OPTIONS with halt_on_error=1: any vptr finding not suppressed still fails the run).
  target_compile_options(evigrid_sanitizers INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined -fsanitize-recover=vptr)
  target_link_options(evigrid_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
if(EVIGRID_FUZZ)
  # The libraries a fuzz target links carry the fuzzer's coverage instrumentation and ASan/UBSan
  # (the fuzz preset builds only the fuzz targets).
  target_compile_options(evigrid_sanitizers INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(evigrid_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
if(EVIGRID_TSAN)
  target_compile_options(evigrid_sanitizers INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(evigrid_sanitizers INTERFACE -fsanitize=thread)
endif()

# evigrid_project_options: what every evigrid target links privately.
add_library(evigrid_project_options INTERFACE)
target_link_libraries(evigrid_project_options INTERFACE evigrid_warnings evigrid_sanitizers)

add_subdirectory(src)
add_subdirectory(drivers)
add_subdirectory(pipeline)
add_subdirectory(tools)

if(EVIGRID_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EVIGRID_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
