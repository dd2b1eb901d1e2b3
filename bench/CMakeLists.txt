# hxdem-bench: engine throughput on a settled paper-case bed (not a test; it
# prints figures). See bench/README.md.
add_executable(hxdem-bench
  main.cc
  bench_flags.cc
  slab_bed.cc
  bed_file.cc
)
target_link_libraries(hxdem-bench PRIVATE hxdem_engine)
target_compile_options(hxdem-bench PRIVATE ${HXDEM_WARNINGS})
if(HXDEM_NATIVE)
  target_compile_options(hxdem-bench PRIVATE -march=native)
endif()

# The service's load test (bench/load/).
if(TARGET hxdem_case AND TARGET hxdem_proto)
  add_subdirectory(load)
endif()
