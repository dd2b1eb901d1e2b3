include(GoogleTest)
# Tests name project headers by their path from the repository root, as the
# code does ("server/runner/run_job.h", "tests/server/service_fixture.h").
include_directories(${PROJECT_SOURCE_DIR})
add_subdirectory(engine)
add_subdirectory(case)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(python)

# The committed fuzz corpus (seeds and every crash found), replayed through
# each fuzz target with the normal compiler (fuzz/CMakeLists.txt).
foreach(target case_json page_token)
  add_test(NAME FuzzCorpus.${target}
           COMMAND fuzz_replay_${target} ${PROJECT_SOURCE_DIR}/fuzz/corpus/${target})
endforeach()
