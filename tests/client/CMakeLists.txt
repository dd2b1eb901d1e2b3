# Client tests: unit tests of the proto-free parts always; formatter tests when
# the protos build; the end-to-end test when the server builds too.
add_executable(client_unit_test
  args_test.cc
  progress_bar_test.cc
  request_id_test.cc
  text_table_test.cc
)
target_link_libraries(client_unit_test PRIVATE hxdem_cli_core GTest::gtest_main)
target_compile_options(client_unit_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(client_unit_test)

# common/'s SHA-256, used by both client and server; tested once, here.
add_executable(common_sha256_test sha256_test.cc)
target_link_libraries(common_sha256_test PRIVATE hxdem_common GTest::gtest_main)
target_compile_options(common_sha256_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(common_sha256_test)

add_executable(client_format_test
  job_format_test.cc
  results_format_test.cc
  grpc_session_test.cc
)
target_link_libraries(client_format_test PRIVATE hxdem_cli GTest::gtest_main)
target_compile_options(client_format_test PRIVATE ${HXDEM_WARNINGS})
gtest_discover_tests(client_format_test)

add_executable(client_e2e_test client_e2e_test.cc subprocess.cc)
target_link_libraries(client_e2e_test PRIVATE GTest::gtest_main)
target_compile_options(client_e2e_test PRIVATE ${HXDEM_WARNINGS})
target_compile_definitions(client_e2e_test PRIVATE
  HXDEM_CLIENT_PATH="$<TARGET_FILE:hxdem>"
  HXDEMD_PATH="$<TARGET_FILE:hxdemd>")
add_dependencies(client_e2e_test hxdem hxdemd)
# The e2e test runs short simulations; give it room but keep it out of
# parallel runs with other e2e suites competing for the 2 cores.
gtest_discover_tests(client_e2e_test PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
