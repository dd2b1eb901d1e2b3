# hxdem_engine: the DEM engine. Pure C++ (Eigen, OpenMP): no RPC, database or
# file I/O here; tests/engine/engine_purity_test enforces it.
add_library(hxdem_engine
  src/material.cc
  src/particles.cc
  src/walls.cc
  src/wall_contacts.cc
  src/simulation.cc
  src/simulation_lists.cc
  src/simulation_state.cc
  src/neighbor_list.cc
  src/huge_pages.cc
  src/pair_kernel.cc
  src/analysis.cc
  src/discharge_recorder.cc
  src/study_geometry.cc
  src/study.cc
  src/progress_estimate.cc
)
# Public headers as "hxdem/...", internal ones by their path, "engine/src/...".
target_include_directories(hxdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${PROJECT_SOURCE_DIR})
# hxdem_common: the standard-library-only pieces shared with the case library
# (bed formulas; see common/CMakeLists.txt).
target_link_libraries(hxdem_engine PUBLIC hxdem_common Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(hxdem_engine PRIVATE ${HXDEM_WARNINGS})
target_compile_definitions(hxdem_engine PRIVATE HXDEM_VERSION="${PROJECT_VERSION}")
if(HXDEM_NATIVE)
  # No contraction into fused multiply-adds: the vector pair kernel and the
  # scalar path must round alike (src/pair_kernel.h).
  target_compile_options(hxdem_engine PRIVATE -march=native -ffp-contract=off)
endif()
# The vectorised pair kernel (src/pair_kernel.h): its own file built for AVX2,
# chosen at run time, so a generic build still uses AVX2 where the CPU has it. GCC's vector extensions; other compilers use the scalar path.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_sources(hxdem_engine PRIVATE src/pair_kernel_avx2.cc)
  set_source_files_properties(src/pair_kernel_avx2.cc PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  target_compile_definitions(hxdem_engine PRIVATE HXDEM_PAIR_KERNEL_X86)
endif()
set_target_properties(hxdem_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
