// hxdemd: the hxdem simulation server.
//
// Opens the job store in the data directory, starts the job workers and
// serves hxdem.v1.Simulations (plus grpc.health.v1 and reflection) until
// SIGTERM or SIGINT. See DaemonUsage() (server/service/daemon_flags.cc) for
// the flags and README-level behaviour.
//
// Exit status: 0 after a clean shutdown, 2 for bad flags, 1 when the server
// cannot start (store, directory, address).
#include <dlfcn.h>
#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include "server/runner/atomic_file.h"
#include "server/service/authenticator.h"
#include "server/service/daemon_flags.h"
#include "server/service/engine_job_runner.h"
#include "server/service/job_manager.h"
#include "server/service/simulations_service.h"
#include "server/service/tokens.h"
#include "server/store/job_store.h"

namespace {

// `hxdemd token ...`: edits the tokens file; a running server picks the
// change up on SIGHUP. Exit 0, 1 (file problems) or 2 (usage).
int RunTokenCommand(const hxdem::server::TokenCommand& cmd) {
  using hxdem::server::TokenSet;
  auto set = TokenSet::Load(cmd.tokens_file);
  if (!set.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", set.status().message().c_str());
    return 1;
  }
  if (cmd.action == "list") {
    for (const auto& e : set->entries()) {
      std::printf("%s %s\n", e.name.c_str(), hxdem::server::RoleName(e.role));
    }
    return 0;
  }
  if (cmd.action == "remove") {
    if (!set->Remove(cmd.name)) {
      std::fprintf(stderr, "hxdemd: no token named %s in %s (see `hxdemd token list`)\n",
                   cmd.name.c_str(), cmd.tokens_file.c_str());
      return 1;
    }
  }
  std::string token;
  if (cmd.action == "add") {
    auto made = set->NewToken(cmd.name, *hxdem::server::ParseRole(cmd.role));
    if (!made.ok()) {
      std::fprintf(stderr, "hxdemd: %s\n", made.status().message().c_str());
      return 1;
    }
    token = made->first;
    set->Add(std::move(made->second));
  }
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(cmd.tokens_file).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  // Only hashes are stored, but nobody else needs to read them either.
  const mode_t old_mask = umask(077);
  hxdem::Status written = hxdem::server::WriteFileAtomically(cmd.tokens_file, set->Format());
  umask(old_mask);
  if (!written.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", written.message().c_str());
    return 1;
  }
  if (cmd.action == "add") {
    // The only time the token is shown: it is not stored anywhere.
    std::printf("%s\n", token.c_str());
    std::fprintf(stderr,
                 "hxdemd: token %s (%s) added to %s; it is shown only now. Give it to its user "
                 "(hxdem --token or HXDEM_TOKEN); a running hxdemd needs SIGHUP to see it.\n",
                 cmd.name.c_str(), cmd.role.c_str(), cmd.tokens_file.c_str());
  } else {
    std::fprintf(stderr, "hxdemd: token %s removed from %s; SIGHUP a running hxdemd\n",
                 cmd.name.c_str(), cmd.tokens_file.c_str());
  }
  return 0;
}

bool ReadWholeFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream text;
  text << in.rdbuf();
  *out = text.str();
  return true;
}

// TLS credentials from --tls-cert/--tls-key, or plain text without them.
std::shared_ptr<grpc::ServerCredentials> ServerCredentials(
    const hxdem::server::DaemonFlags& flags, std::string* error) {
  if (flags.tls_cert.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  if (!ReadWholeFile(flags.tls_key, &pair.private_key) ||
      !ReadWholeFile(flags.tls_cert, &pair.cert_chain)) {
    *error = "cannot read --tls-cert " + flags.tls_cert + " or --tls-key " + flags.tls_key +
             ": " + std::strerror(errno);
    return nullptr;
  }
  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back(std::move(pair));
  return grpc::SslServerCredentials(options);
}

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
  // One server per data directory: two would both re-queue and run the
  // other's jobs. The lock lives as long as this process (the kernel drops
  // it on any exit, kill -9 included), so a stale lock file is harmless.
  const std::string lock_path = (std::filesystem::path(flags.data_dir) / "hxdemd.lock").string();
  const int lock_fd = open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd < 0) {
    std::fprintf(stderr, "hxdemd: cannot open %s: %s; choose a writable --data-dir\n",
                 lock_path.c_str(), std::strerror(errno));
    return 1;
  }
  if (flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    char holder[32] = {0};
    const ssize_t n = pread(lock_fd, holder, sizeof holder - 1, 0);
    std::string pid = n > 0 ? std::string(holder, static_cast<size_t>(n)) : "";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    std::fprintf(stderr,
                 "hxdemd: another hxdemd%s is already serving the data directory %s; stop it "
                 "first, or give this one its own --data-dir\n",
                 pid.empty() ? "" : (" (pid " + pid + ")").c_str(), flags.data_dir.c_str());
    close(lock_fd);
    return 1;
  }
  const std::string pid_text = std::to_string(getpid()) + "\n";
  if (ftruncate(lock_fd, 0) != 0 ||
      pwrite(lock_fd, pid_text.data(), pid_text.size(), 0) != static_cast<ssize_t>(pid_text.size())) {
    std::fprintf(stderr, "hxdemd: warning: cannot write the pid into %s: %s\n", lock_path.c_str(),
                 std::strerror(errno));
  }

  auto tokens = hxdem::server::TokenSet::Load(flags.TokensPath());
  if (!tokens.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", tokens.status().message().c_str());
    return 1;
  }
  if (hxdem::Status exposed = hxdem::server::CheckExposure(flags, !tokens->empty()); !exposed.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", exposed.message().c_str());
    return 1;
  }
  std::string credentials_error;
  std::shared_ptr<grpc::ServerCredentials> credentials = ServerCredentials(flags, &credentials_error);
  if (!credentials) {
    std::fprintf(stderr, "hxdemd: %s\n", credentials_error.c_str());
    return 1;
  }
  const size_t token_count = tokens->entries().size();
  hxdem::server::Authenticator auth(std::move(tokens.value()));

  const std::string db_path = (std::filesystem::path(flags.data_dir) / "jobs.sqlite").string();
  hxdem::server::JobStoreOptions store_options;
  store_options.fsync_every_commit = flags.fsync_every_commit;
  auto store = JobStore::Open(db_path, store_options);
  if (!store.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", store.status().message().c_str());
    return 1;
  }

  hxdem::server::JobManagerOptions options;
  options.data_dir = flags.data_dir;
  options.workers = flags.workers;
  options.job_nice = flags.job_nice;
  options.max_queued = flags.max_queued;
  options.max_interruptions = flags.max_interruptions;
  options.retain_days = flags.retain_days;
  options.limits.max_particles = flags.max_particles;
  options.limits.max_steps = flags.max_steps;
  options.limits.max_job_memory = flags.max_job_memory_mib << 20;
  hxdem::server::RunJobOptions run_options;
  run_options.threads = flags.threads;
  run_options.max_particles = flags.max_particles;
  run_options.checkpoint_minutes = flags.checkpoint_minutes;
  run_options.checkpoint_every_steps = flags.test_checkpoint_steps;
  run_options.hold_after_checkpoint = flags.test_hold_after_checkpoint;
  auto manager = JobManager::Start(std::move(store.value()),
                                   hxdem::server::EngineJobRunner(run_options), std::move(options));
  if (!manager.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", manager.status().message().c_str());
    return 1;
  }

  hxdem::server::SimulationsService service(manager->get(), &auth);
  grpc::EnableDefaultHealthCheckService(true);
  if (flags.reflection && dlopen(HXDEM_GRPC_REFLECTION_LIBRARY, RTLD_NOW | RTLD_GLOBAL) == nullptr) {
    // Loading it registers the reflection plugin with every later ServerBuilder.
    std::fprintf(stderr, "hxdemd: --reflection: cannot load %s: %s\n", HXDEM_GRPC_REFLECTION_LIBRARY,
                 dlerror());
    (*manager)->Shutdown();
    return 1;
  }
  grpc::ServerBuilder builder;
  int bound_port = 0;
  builder.AddListeningPort(flags.listen, credentials, &bound_port);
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
  std::printf("hxdemd listening on %s:%d (data dir %s, %d worker%s, %s, %s)\n", host.c_str(),
              bound_port, flags.data_dir.c_str(), flags.workers, flags.workers == 1 ? "" : "s",
              flags.tls_cert.empty() ? "plain text" : "TLS",
              token_count == 0 ? "no tokens: every caller is admin"
                               : (std::to_string(token_count) + " token(s)").c_str());
  std::fflush(stdout);

  // Every thread started above inherited the blocked signals, so only this
  // sigwait sees them (no async-signal-safety concerns).
  int signal_number = 0;
  for (;;) {
    sigwait(&stop_signals, &signal_number);
    if (signal_number != SIGHUP) break;
    auto reloaded = hxdem::server::TokenSet::Load(flags.TokensPath());
    if (!reloaded.ok()) {
      std::fprintf(stderr, "hxdemd: SIGHUP: keeping the old tokens: %s\n",
                   reloaded.status().message().c_str());
    } else if (hxdem::Status exposed = hxdem::server::CheckExposure(flags, !reloaded->empty());
               !exposed.ok()) {
      std::fprintf(stderr, "hxdemd: SIGHUP: keeping the old tokens: %s\n", exposed.message().c_str());
    } else {
      std::fprintf(stderr, "hxdemd: SIGHUP: %zu token(s) from %s\n", reloaded->entries().size(),
                   flags.TokensPath().c_str());
      auth.Replace(std::move(reloaded.value()));
    }
  }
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
  auto getenv = [](const char* name) { return std::getenv(name); };
  if (!args.empty() && args[0] == "token") {
    auto cmd = hxdem::server::ParseTokenCommand({args.begin() + 1, args.end()}, getenv);
    if (!cmd.ok()) {
      std::fprintf(stderr, "hxdemd: %s\n", cmd.status().message().c_str());
      return 2;
    }
    return RunTokenCommand(cmd.value());
  }
  auto flags = hxdem::server::ParseDaemonFlags(args, getenv);
  if (!flags.ok()) {
    std::fprintf(stderr, "hxdemd: %s\n", flags.status().message().c_str());
    return 2;
  }
  if (flags->help) {
    std::fputs(hxdem::server::DaemonUsage().c_str(), stdout);
    return 0;
  }
  // A file-size limit (ulimit -f) or a full disk must fail the write, which
  // the server reports and survives, not kill the process with SIGXFSZ.
  signal(SIGXFSZ, SIG_IGN);
  // Block the stop signals before any thread exists, so all threads inherit
  // the mask and Run() can collect them with sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGHUP);  // re-read the tokens file
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  return Run(flags.value(), stop_signals);
}
