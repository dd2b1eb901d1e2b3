# Server tests: one executable per library under test. An executable may span
# several files that share a fixture header (store_test_fixture.h,
# service_fixture.h).

add_executable(store_test
  store_test.cc
  store_schema_test.cc
  store_list_test.cc
  store_concurrency_test.cc
  store_group_test.cc
)
target_link_libraries(store_test PRIVATE hxdem_store GTest::gtest_main)
target_compile_options(store_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(store_test)

# Result files (server/runner/): built from hand-made StudyResults, no
# simulation; and checkpoint files, from a second of a small study.
add_executable(results_test results_test.cc checkpoint_file_test.cc replica_pool_test.cc)
target_link_libraries(results_test PRIVATE hxdem_results hxdem_engine GTest::gtest_main)
target_compile_options(results_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(results_test)

# The gRPC service (server/service/) against a real server on a loopback port.
# Most tests inject a scripted runner; the EngineServiceTest cases run the
# real engine.
find_package(SQLite3 REQUIRED)  # service_fault_test.cc's faulty VFS
add_executable(service_test
  auth_test.cc
  case_cache_test.cc
  service_fault_test.cc
  service_test.cc
  service_stream_test.cc
  service_group_test.cc
  job_handoff_test.cc
  daemon_flags_test.cc
  file_digest_test.cc
  grpc_status_test.cc
)
target_link_libraries(service_test PRIVATE hxdem_service hxdem_engine_job_runner SQLite::SQLite3
                                           GTest::gtest_main)
target_compile_options(service_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(service_test DISCOVERY_TIMEOUT 30)

# hxdemd as a child process: kill -9 and restart, SIGTERM, flags, TLS and
# tokens (daemon_security_test.cc makes a test CA with the openssl CLI).
add_executable(restart_test restart_test.cc daemon_security_test.cc)
target_link_libraries(restart_test PRIVATE hxdem_proto hxdem_case hxdem_store GTest::gtest_main)
target_compile_definitions(restart_test PRIVATE HXDEMD_PATH="$<TARGET_FILE:hxdemd>")
target_compile_options(restart_test PRIVATE ${HXDEM_WARNINGS})
add_dependencies(restart_test hxdemd)
gtest_discover_tests(restart_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)

# hxdem-run as a child process: how it reports invalid cases (no simulation).
add_executable(hxdem_run_test hxdem_run_test.cc)
target_link_libraries(hxdem_run_test PRIVATE hxdem_case GTest::gtest_main)
get_filename_component(HXDEM_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
target_compile_definitions(hxdem_run_test PRIVATE HXDEM_RUN_PATH="$<TARGET_FILE:hxdem-run>"
                                                  HXDEM_SOURCE_DIR="${HXDEM_REPO_ROOT}")
target_compile_options(hxdem_run_test PRIVATE ${HXDEM_WARNINGS})
add_dependencies(hxdem_run_test hxdem-run)
gtest_discover_tests(hxdem_run_test)
