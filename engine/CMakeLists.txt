# hxdem_engine: the DEM engine. Pure C++ (Eigen, OpenMP): no RPC, database or
# file I/O here; tests/engine/engine_purity_test enforces it.
add_library(hxdem_engine
  src/material.cc
  src/particles.cc
  src/walls.cc
  src/simulation.cc
  src/neighbor_list.cc
  src/analysis.cc
  src/discharge_recorder.cc
  src/study_geometry.cc
  src/study.cc
)
target_include_directories(hxdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# hxdem_common: the standard-library-only pieces shared with the case library
# (bed formulas; see common/CMakeLists.txt).
target_link_libraries(hxdem_engine PUBLIC hxdem_common Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(hxdem_engine PRIVATE ${HXDEM_WARNINGS})
target_compile_definitions(hxdem_engine PRIVATE HXDEM_VERSION="${PROJECT_VERSION}")
if(HXDEM_NATIVE)
  target_compile_options(hxdem_engine PRIVATE -march=native)
endif()
set_target_properties(hxdem_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
