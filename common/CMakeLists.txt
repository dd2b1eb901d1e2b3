# hxdem_common: small standard-library-only pieces that both the server and
# the client need (today: SHA-256). It must never depend on the engine, the
# protos or gRPC: the client links it.
add_library(hxdem_common STATIC sha256.cc)
target_include_directories(hxdem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(hxdem_common PRIVATE ${HXDEM_WARNINGS})
