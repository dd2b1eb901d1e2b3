# hxdem-bench: engine throughput on a settled paper-case bed (not a test; it
# prints figures). See bench/README.md.
add_executable(hxdem-bench
  main.cc
  bench_flags.cc
  slab_bed.cc
  bed_file.cc
)
target_link_libraries(hxdem-bench PRIVATE hxdem_engine)
target_include_directories(hxdem-bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(hxdem-bench PRIVATE ${HXDEM_WARNINGS})
if(HXDEM_NATIVE)
  target_compile_options(hxdem-bench PRIVATE -march=native)
endif()

# hxdem-cache-probe: the cache and memory speed one thread gets (bench/README.md).
add_executable(hxdem-cache-probe cache_probe.cc)
target_compile_options(hxdem-cache-probe PRIVATE ${HXDEM_WARNINGS})

# The service's load test (bench/load/).
add_subdirectory(load)
