# The Python package (python/hxdem) under pytest, run by ctest so that the
# README's test command runs it. PYTHONPATH joins the package (source tree),
# its generated stubs (build tree) and these tests' helpers.
if(NOT HXDEM_PYTHON)
  message(STATUS "python3 not found: the Python tests are not run")
  return()
endif()

set(hxdem_pytest ${HXDEM_PYTHON} -m pytest -q -p no:cacheprovider)
set(hxdem_pyenv
  "PYTHONPATH=${HXDEM_PYTHON_SOURCE_DIR}:${HXDEM_PYTHON_BUILD_DIR}:${CMAKE_CURRENT_SOURCE_DIR}"
  "MPLBACKEND=Agg"
  "HXDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# Loading, figure data and comparisons on synthetic results (seconds).
add_test(NAME python_results_test
         COMMAND ${hxdem_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_results.py
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py ${CMAKE_CURRENT_SOURCE_DIR}/test_compare.py)
set(hxdem_results_env "${hxdem_pyenv}")
list(APPEND hxdem_results_env "HXDEM_CLI=$<TARGET_FILE:hxdem>")
set_tests_properties(python_results_test PROPERTIES ENVIRONMENT "${hxdem_results_env}" TIMEOUT 300)

# `hxdem report` on a finished quick job (cases/quick.json through hxdem-run,
# about 30 s on 2 cores), and the page in headless Chromium where installed.
add_test(NAME python_report_e2e_test COMMAND ${hxdem_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_report_e2e.py)
set_tests_properties(python_report_e2e_test PROPERTIES
  ENVIRONMENT "${hxdem_pyenv};HXDEM_CLI=$<TARGET_FILE:hxdem>;HXDEM_RUN=$<TARGET_FILE:hxdem-run>"
  TIMEOUT 900 RUN_SERIAL TRUE)

# The validation scripts (validation/sensitivity_table.py, liggghts/compare.py)
# on the summary.json of a tiny hxdem-run case (seconds): the seam between
# the results JSON and its readers.
add_test(NAME python_validation_scripts_test
         COMMAND ${hxdem_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_validation_scripts.py)
set_tests_properties(python_validation_scripts_test PROPERTIES
  ENVIRONMENT "${hxdem_pyenv};HXDEM_RUN=$<TARGET_FILE:hxdem-run>" TIMEOUT 300)

# validation/progress_replay.py on a synthetic run whose answer the engine's
# progress test also asserts (no build needed).
add_test(NAME python_progress_replay_test
         COMMAND ${hxdem_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_progress_replay.py)
set_tests_properties(python_progress_replay_test PROPERTIES ENVIRONMENT "${hxdem_pyenv}" TIMEOUT 60)

# hxdem.Client against a real hxdemd on a loopback port (tiny case, seconds).
if(TARGET hxdem_python_stubs)
  add_test(NAME python_client_test COMMAND ${hxdem_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/test_client.py)
  set_tests_properties(python_client_test PROPERTIES
    ENVIRONMENT "${hxdem_results_env};HXDEMD=$<TARGET_FILE:hxdemd>" TIMEOUT 600)
endif()
