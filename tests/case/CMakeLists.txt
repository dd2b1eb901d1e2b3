# Tests of the case library (hxdem_case), the reference case files and, when
# the engine target exists, the case -> StudyConfig translation.
get_filename_component(HXDEM_REPO_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

add_executable(case_library_test
  case_file_test.cc
  case_validation_test.cc
  case_sweep_test.cc
  reference_cases_test.cc
)
target_link_libraries(case_library_test PRIVATE hxdem_case GTest::gtest_main)
target_compile_options(case_library_test PRIVATE ${HXDEM_WARNINGS})
# The reference cases are read from the source tree: cases/paper.json, cases/quick.json.
target_compile_definitions(case_library_test PRIVATE HXDEM_SOURCE_DIR="${HXDEM_REPO_ROOT}")
gtest_discover_tests(case_library_test)

# study_from_case.cc belongs to hxdem_runner (server/runner/); compiled in
# directly here so the translation is tested without the rest of the runner.
add_executable(study_from_case_test
  study_from_case_test.cc
  ${HXDEM_REPO_ROOT}/server/runner/study_from_case.cc
)
target_link_libraries(study_from_case_test PRIVATE hxdem_case hxdem_engine GTest::gtest_main)
target_compile_options(study_from_case_test PRIVATE ${HXDEM_WARNINGS})
target_compile_definitions(study_from_case_test PRIVATE HXDEM_SOURCE_DIR="${HXDEM_REPO_ROOT}")
gtest_discover_tests(study_from_case_test)
