// hxdemd: the hxdem simulation server.
//
// Opens the job store in the data directory, starts the job workers and
// serves hxdem.v1.Simulations (plus grpc.health.v1 and reflection) until
// SIGTERM or SIGINT. See DaemonUsage() (server/service/daemon_flags.cc) for
// the flags and README-level behaviour.
//
// Exit status: 0 after a clean shutdown, 2 for bad flags, 1 when the server
// cannot start (store, directory, address).
#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "server/service/daemon_flags.h"
#include "server/service/engine_job_runner.h"
#include "server/service/job_manager.h"
#include "server/service/simulations_service.h"
#include "server/store/job_store.h"

namespace {

// How long in-flight RPCs get to finish after SIGTERM before they are
// cancelled. Also bounds the wait for idle client connections, which close
// only once their client reads the server's GOAWAY.
constexpr std::chrono::seconds kShutdownGrace{5};

int Run(const hxdem::server::DaemonFlags& flags, const sigset_t& stop_signals) {
  using hxdem::server::JobManager;
  using hxdem::server::JobStore;

  std::error_code ec;
  std::filesystem::create_directories(flags.data_dir, ec);
  if (ec) {
    std::fprintf(stderr, "hxdemd: cannot create the data directory %s: %s; choose another with --data-dir\n",
                 flags.data_dir.c_str(), ec.message().c_str());
    return 1;
  }
  const std::string db_path = (std::filesystem::path(flags.data_dir) / "jobs.sqlite").string();
  auto store = JobStore::Open(db_path);
  if (!store.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", store.status().message().c_str());
    return 1;
  }

  hxdem::server::JobManagerOptions options;
  options.data_dir = flags.data_dir;
  options.workers = flags.workers;
  options.max_queued = flags.max_queued;
  options.limits.max_particles = flags.max_particles;
  options.limits.max_steps = flags.max_steps;
  hxdem::server::RunJobOptions run_options;
  run_options.threads = flags.threads;
  run_options.max_particles = flags.max_particles;
  auto manager = JobManager::Start(std::move(store.value()),
                                   hxdem::server::EngineJobRunner(run_options), std::move(options));
  if (!manager.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", manager.status().message().c_str());
    return 1;
  }

  hxdem::server::SimulationsService service(manager->get());
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int bound_port = 0;
  builder.AddListeningPort(flags.listen, grpc::InsecureServerCredentials(), &bound_port);
  builder.RegisterService(&service);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server || bound_port == 0) {
    std::fprintf(stderr,
                 "hxdemd: cannot listen on %s (address in use or not local?): choose another "
                 "with --listen HOST:PORT\n",
                 flags.listen.c_str());
    (*manager)->Shutdown();
    return 1;
  }
  // Tests and scripts read this line to find a port chosen with port 0.
  const std::string host = flags.listen.substr(0, flags.listen.rfind(':'));
  std::printf("hxdemd listening on %s:%d (data dir %s, %d worker%s)\n", host.c_str(), bound_port,
              flags.data_dir.c_str(), flags.workers, flags.workers == 1 ? "" : "s");
  std::fflush(stdout);

  // Every thread started above inherited the blocked stop signals, so only
  // this sigwait sees them (no async-signal-safety concerns).
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  std::fprintf(stderr, "hxdemd: signal %d: stopping; running jobs are re-queued\n", signal_number);

  (*manager)->BeginShutdown();  // stop jobs and end watch streams first
  server->Shutdown(std::chrono::system_clock::now() + kShutdownGrace);
  (*manager)->Shutdown();  // join workers, re-queue interrupted jobs
  std::fprintf(stderr, "hxdemd: stopped\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  auto flags = hxdem::server::ParseDaemonFlags(args, [](const char* name) { return std::getenv(name); });
  if (!flags.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", flags.status().message().c_str());
    return 2;
  }
  if (flags->help) {
    std::fputs(hxdem::server::DaemonUsage().c_str(), stdout);
    return 0;
  }
  // Block the stop signals before any thread exists, so all threads inherit
  // the mask and Run() can collect them with sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  return Run(flags.value(), stop_signals);
}
