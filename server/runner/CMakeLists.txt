# The local runner and the result files, shared by hxdem-run and the server.
#
#   hxdem_results  result files (HDF5 + XDMF, and summary.json as given).
#                  Needs only the engine's headers (plain data types) and
#                  HDF5, so it builds and is tested without a simulation.
#   hxdem_runner   RunJob: case -> StudyConfig -> RunStudy -> files; the one
#                  translation layer between the engine and the protos
#                  (study_from_case.h in, results_proto.h out).
#   hxdem-run      the command-line runner (prints with client/'s formatters).

# FindHDF5 probes with a C compiler; the project itself is C++ only.
enable_language(C)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(hxdem_results
  atomic_file.cc
  checkpoint_file.cc
  h5_writer.cc
  job_outputs.cc
  json_writer.cc
  replica_pool.cc
  results_h5.cc
  tracer_frames.cc
  xdmf.cc
)
# Plain paths rather than the HDF5::HDF5 imported target: that target is
# local to this directory, and hxdem_service (in ../) links us transitively.
target_include_directories(hxdem_results
  PUBLIC ${PROJECT_SOURCE_DIR} ${HDF5_C_INCLUDE_DIRS})  # "server/runner/..."
target_link_libraries(hxdem_results PUBLIC Eigen3::Eigen ${HDF5_C_LIBRARIES})
target_compile_definitions(hxdem_results PUBLIC ${HDF5_C_DEFINITIONS})
target_compile_options(hxdem_results PRIVATE ${HXDEM_WARNINGS})
target_link_libraries(hxdem_results PUBLIC hxdem_engine)

add_library(hxdem_runner study_from_case.cc run_job.cc resolved_config.cc results_proto.cc)
target_link_libraries(hxdem_runner PUBLIC hxdem_results hxdem_engine hxdem_case hxdem_proto)
target_compile_options(hxdem_runner PRIVATE ${HXDEM_WARNINGS})

add_executable(hxdem-run hxdem_run_main.cc)
# The client's presentation library: hxdem-run prints the results table and
# progress line of `hxdem results` / `hxdem watch` (one format for both).
target_link_libraries(hxdem-run PRIVATE hxdem_runner hxdem_cli_format)
target_compile_options(hxdem-run PRIVATE ${HXDEM_WARNINGS})
