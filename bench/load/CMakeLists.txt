# hxdem-load: a bounded, loopback-only load test of hxdemd (not a ctest: it
# prints figures; docs/operations.md has the command and the last figures).
find_package(gRPC CONFIG REQUIRED)  # imported targets are directory-scoped
add_executable(hxdem-load hxdem_load.cc)
target_link_libraries(hxdem-load PRIVATE hxdem_proto hxdem_case gRPC::grpc++ Threads::Threads)
target_compile_options(hxdem-load PRIVATE ${HXDEM_WARNINGS})
