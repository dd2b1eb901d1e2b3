# hxdem_case: parse, validate, serialize and hash case files. Depends on the
# generated protos and hxdem_common only, never on the engine (the client links it for
# `hxdem validate`).
add_library(hxdem_case STATIC
  case_defaults.cc
  case_estimates.cc
  case_hash.cc
  case_sweep.cc
  case_json.cc
  case_unknown_fields.cc
  case_validation.cc
  case_validation_geometry.cc
  results_json.cc
  tube_layout.cc
)
# Public headers as "hxdem/case/...", internal ones as "proto/case/...".
target_include_directories(hxdem_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${PROJECT_SOURCE_DIR})
# hxdem_common for the bed formulas shared with the engine (header-only,
# standard library only: the case library stays engine-free).
target_link_libraries(hxdem_case PUBLIC hxdem_proto hxdem_common)
target_compile_options(hxdem_case PRIVATE ${HXDEM_WARNINGS})
set_target_properties(hxdem_case PROPERTIES POSITION_INDEPENDENT_CODE ON)
