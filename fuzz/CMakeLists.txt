# Fuzzing (issue 9): libFuzzer targets for the two parsers of untrusted
# input, the case JSON (parse + validate) and ListJobs page tokens.
#
#   every build:  fuzz_replay_<target>, the target with a plain main() that
#                 runs the committed corpus (fuzz/corpus/<target>/); ctest
#                 runs it (tests/CMakeLists.txt), so CI needs no clang.
#   -DHXDEM_FUZZ=ON with clang: fuzz_<target>, the libFuzzer binary, with the
#                 libraries it tests instrumented too (docs/operations.md has
#                 the commands).
set(HXDEM_FUZZ_TARGETS case_json page_token)
set(HXDEM_FUZZ_LIBS_case_json hxdem_case)
set(HXDEM_FUZZ_LIBS_page_token hxdem_store)

foreach(target IN LISTS HXDEM_FUZZ_TARGETS)
  add_executable(fuzz_replay_${target} ${target}_fuzz.cc replay_main.cc)
  target_link_libraries(fuzz_replay_${target} PRIVATE ${HXDEM_FUZZ_LIBS_${target}})
  target_include_directories(fuzz_replay_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_replay_${target} PRIVATE ${HXDEM_WARNINGS})
  if(HXDEM_FUZZ)
    add_executable(fuzz_${target} ${target}_fuzz.cc)
    target_link_libraries(fuzz_${target} PRIVATE ${HXDEM_FUZZ_LIBS_${target}})
    target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
endforeach()
