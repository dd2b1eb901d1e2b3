include(GoogleTest)
foreach(dir engine case server client python)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The committed fuzz corpus (seeds and every crash found), replayed through
# each fuzz target with the normal compiler (fuzz/CMakeLists.txt).
foreach(target case_json page_token)
  if(TARGET fuzz_replay_${target})
    add_test(NAME FuzzCorpus.${target}
             COMMAND fuzz_replay_${target} ${PROJECT_SOURCE_DIR}/fuzz/corpus/${target})
  endif()
endforeach()
