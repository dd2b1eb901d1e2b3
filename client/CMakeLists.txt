# The `hxdem` command-line client. It depends on the generated protos and the
# case library only, never on the engine (see docs in client/README.md).

# Proto-free building blocks (argument parsing, progress bar, tables):
# a library of their own so their unit tests build even before the protos do.
add_library(hxdem_cli_core STATIC
  args.cc
  progress_bar.cc
  request_id.cc
  text_table.cc
)
target_include_directories(hxdem_cli_core PUBLIC ${PROJECT_SOURCE_DIR})  # "client/args.h"
# SHA-256 for `hxdem fetch` comes from common/, shared with the server.
target_link_libraries(hxdem_cli_core PUBLIC hxdem_common)
target_compile_options(hxdem_cli_core PRIVATE ${HXDEM_WARNINGS})

# Everything that speaks the protocol; `main.cc` alone stays out so the
# formatters can be unit-tested.
# The presentation of the protocol's messages (jobs, progress, results):
# protos only, no gRPC. hxdem-run links it too, so a local run prints the
# same results table and progress line as `hxdem results` / `hxdem watch`.
add_library(hxdem_cli_format STATIC
  job_format.cc
  results_format.cc
)
target_link_libraries(hxdem_cli_format PUBLIC hxdem_cli_core hxdem_proto hxdem_case)
target_compile_options(hxdem_cli_format PRIVATE ${HXDEM_WARNINGS})

add_library(hxdem_cli STATIC
  grpc_session.cc
  help.cc
  command_submit.cc
  command_jobs.cc
  command_group.cc
  command_watch.cc
  command_results.cc
  command_fetch.cc
  command_validate.cc
  command_report.cc
  run.cc
)
target_link_libraries(hxdem_cli PUBLIC hxdem_cli_format)
target_compile_options(hxdem_cli PRIVATE ${HXDEM_WARNINGS})
# `hxdem report` runs the Python package of this source tree (python/) with
# the stubs of this build tree, through the interpreter found at configure
# time; HXDEM_PYTHONPATH / HXDEM_PYTHON override both at run time.
set_source_files_properties(command_report.cc PROPERTIES COMPILE_DEFINITIONS
  "HXDEM_PYTHON_DEFAULT=\"${HXDEM_PYTHON}\";HXDEM_PYTHON_SOURCE_DIR=\"${HXDEM_PYTHON_SOURCE_DIR}\";HXDEM_PYTHON_BUILD_DIR=\"${HXDEM_PYTHON_BUILD_DIR}\"")

add_executable(hxdem main.cc)
target_link_libraries(hxdem PRIVATE hxdem_cli)
target_compile_options(hxdem PRIVATE ${HXDEM_WARNINGS})
