# BBA algebra, the grid fusion kernels and the grid quality reduction (issue 2).
# Each kernel path is its own translation unit with its own flags: the scalar reference must not be
# vectorised, the portable path must be, and the AVX2 / AVX-512 units get their -m flags (x86-64
# only) while the rest of the library stays baseline, so one binary runs on any x86-64 and picks a
# path at run time (src/simd_path.cpp). -ffp-contract=off keeps every fusion path bit-identical to
# the scalar rule.
target_sources(evigrid_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/bba.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simd_path.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_scalar.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_portable.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quality.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quality_scalar.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quality_portable.cpp
)
# src/grid_kernels.hpp is included as "src/grid_kernels.hpp".
target_include_directories(evigrid_core PRIVATE ${PROJECT_SOURCE_DIR})

set(_evigrid_gnu "$<CXX_COMPILER_ID:GNU>")
set_source_files_properties(
  ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_scalar.cpp ${CMAKE_CURRENT_LIST_DIR}/quality_scalar.cpp
  PROPERTIES COMPILE_OPTIONS "$<IF:${_evigrid_gnu},-fno-tree-vectorize,-fno-vectorize;-fno-slp-vectorize>;-ffp-contract=off")
# -fno-trapping-math lets the vectoriser if-convert the total-conflict selects (it changes no value,
# only the assumption that FP exceptions could be observed).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_portable.cpp
  PROPERTIES COMPILE_OPTIONS "-ftree-vectorize;$<${_evigrid_gnu}:-fvect-cost-model=dynamic>;-fno-trapping-math;-ffp-contract=off")
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/quality_portable.cpp
  PROPERTIES COMPILE_OPTIONS "-ftree-vectorize;$<${_evigrid_gnu}:-fvect-cost-model=dynamic>;-fassociative-math;-fno-signed-zeros;-fno-trapping-math")

if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(evigrid_core PRIVATE
    ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_avx2.cpp
    ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_avx512.cpp
    ${CMAKE_CURRENT_LIST_DIR}/quality_avx2.cpp
    ${CMAKE_CURRENT_LIST_DIR}/quality_avx512.cpp
  )
  set_source_files_properties(
    ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_avx2.cpp ${CMAKE_CURRENT_LIST_DIR}/quality_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(
    ${CMAKE_CURRENT_LIST_DIR}/fusion_kernel_avx512.cpp ${CMAKE_CURRENT_LIST_DIR}/quality_avx512.cpp
    PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off")
endif()
