# server/: the job store, the runner (shared with hxdem-run), the gRPC service
# library and the hxdemd daemon.
add_subdirectory(store)
add_subdirectory(runner)

# Imported targets are directory-scoped: find them again here.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# hxdem_service: the Simulations service, job manager, watch/download streams
# and error mapping. Protos, the case library and the store only, no engine
# header: the simulation comes in as a JobRunner speaking protos (the runner
# translates, server/runner/results_proto.h), so the service tests run
# without the engine.
add_library(hxdem_service STATIC
  service/authenticator.cc
  service/case_cache.cc
  service/daemon_flags.cc
  service/download_reactor.cc
  service/file_digest.cc
  service/grpc_status.cc
  service/job_channel.cc
  service/job_manager.cc
  service/job_proto.cc
  service/progress_handoff.cc
  service/simulations_service.cc
  service/tokens.cc
  service/watch_reactor.cc
)
target_include_directories(hxdem_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hxdem_service PUBLIC hxdem_proto hxdem_case hxdem_store hxdem_common gRPC::grpc++
                                            Threads::Threads)
target_compile_options(hxdem_service PRIVATE ${HXDEM_WARNINGS})
target_compile_definitions(hxdem_service PRIVATE HXDEM_VERSION="${PROJECT_VERSION}")

# The production JobRunner (RunJob from server/runner) and the daemon.
add_library(hxdem_engine_job_runner STATIC service/engine_job_runner.cc)
target_link_libraries(hxdem_engine_job_runner PUBLIC hxdem_service hxdem_runner)
target_compile_options(hxdem_engine_job_runner PRIVATE ${HXDEM_WARNINGS})

add_executable(hxdemd hxdemd.cc)
# Reflection is loaded with dlopen, only for --reflection: the library
# registers its plugin in a static initializer, so merely linking it
# would serve reflection on every server.
target_link_libraries(hxdemd PRIVATE hxdem_engine_job_runner ${CMAKE_DL_LIBS})
target_compile_definitions(hxdemd PRIVATE
  HXDEM_GRPC_REFLECTION_LIBRARY="$<TARGET_FILE:gRPC::grpc++_reflection>")
target_compile_options(hxdemd PRIVATE ${HXDEM_WARNINGS})
