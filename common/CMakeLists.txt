# hxdem_common: small standard-library-only pieces shared across the layers:
# SHA-256 (server and client) and the header-only bed formulas (engine and
# case library, hxdem/common/bed_formulas.h). It must never depend on the
# engine, the protos or gRPC: the client and the engine both link it.
add_library(hxdem_common STATIC sha256.cc)
target_include_directories(hxdem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(hxdem_common PRIVATE ${HXDEM_WARNINGS})
set_target_properties(hxdem_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
