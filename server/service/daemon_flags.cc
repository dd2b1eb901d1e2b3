#include "server/service/daemon_flags.h"

#include <charconv>
#include <cstdlib>
#include <limits>

namespace hxdem::server {
namespace {

// Parses a whole decimal integer in [min, max]; false otherwise.
bool ParseInt(const std::string& text, int64_t min, int64_t max, int64_t* out) {
  int64_t value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty() || value < min || value > max) return false;
  *out = value;
  return true;
}

}  // namespace

std::string DaemonUsage() {
  return R"(hxdemd: the hxdem simulation server (gRPC service hxdem.v1.Simulations)

Usage: hxdemd [flags]

  --listen HOST:PORT   address to serve on (env HXDEM_LISTEN; default 127.0.0.1:50051).
                       Port 0 picks a free port; the bound address is printed at start.
  --data-dir DIR       job database (DIR/jobs.sqlite) and result files (DIR/jobs/<id>/)
                       (env HXDEM_DATA_DIR; default var/hxdem)
  --workers N          jobs run at the same time (default 1)
  --threads M          engine threads per job, 0: all cores (default: the case's
                       numerics.threads, which defaults to all cores)
  --job-nice N         run each job's engine threads N nice levels below the server's
                       other threads, 0 to 19 (default 0: the same priority); see
                       docs/operations.md, Load, for what it gains and costs
  --max-queued N       refuse new jobs while N are queued (default 1000)
  --max-particles N    refuse cases estimated above N particles (default 200000)
  --max-steps N        refuse cases estimated above N time steps (default 50000000)
  --store-sync full|normal  full (default): fsync every job-store commit, so an accepted
                       job survives a power cut; normal: faster submits, survives any
                       crash of hxdemd but may lose the last commits on a power cut
  --max-job-memory MIB  refuse cases whose estimated peak memory is above MIB MiB
                       (default: half of this machine's memory)
  --max-interruptions N  a job the server died under N times is FAILED instead of run
                       again (default 3; 0: no cap)
  --retain-days N      delete finished jobs (record and files) N days after they end
                       (default 0: keep them; `hxdem delete JOB` removes one at once)
  --checkpoint-minutes M  a running job writes its whole state to DIR/jobs/<id>/checkpoint.hxck
                       every M minutes of wall time (default 10; decimals allowed; 0: never);
                       a job interrupted by a crash or a restart resumes from it
  --tls-cert FILE      serve TLS with this PEM certificate (chain); needs --tls-key
  --tls-key FILE       the PEM private key of --tls-cert
  --tokens FILE        bearer tokens (default DIR/tokens); with at least one token every
                       call needs one (`hxdem --token`), and users see only their own jobs
  --insecure           allow a non-loopback --listen without TLS and tokens
  --reflection         serve gRPC server reflection (off by default)
  --help               print this text

       hxdemd token add NAME [--role user|admin]   create a token, print it once
       hxdemd token list                           names and roles
       hxdemd token remove NAME                    revoke (SIGHUP a running hxdemd)
  (token commands take --data-dir DIR or --tokens FILE like the server)

One hxdemd per data directory: a second one refuses to start (DIR/hxdemd.lock, flock).
On start the server prints "hxdemd listening on HOST:PORT". SIGTERM or SIGINT stops it:
running jobs write a checkpoint and are put back in the queue; they resume after a restart.
SIGHUP re-reads the tokens file. On a loopback address with no tokens every caller may see
every job (a one-user laptop); anything else needs TLS and tokens, or --insecure.
Health checking (grpc.health.v1) is always on and needs no token.
)";
}

Result<DaemonFlags> ParseDaemonFlags(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv) {
  DaemonFlags flags;
  if (const char* env = getenv("HXDEM_LISTEN"); env && *env) flags.listen = env;
  if (const char* env = getenv("HXDEM_DATA_DIR"); env && *env) flags.data_dir = env;

  constexpr int64_t kIntMax = std::numeric_limits<int>::max();
  constexpr int64_t kInt64Max = std::numeric_limits<int64_t>::max();
  for (size_t i = 0; i < args.size(); ++i) {
    std::string name = args[i];
    std::string value;
    bool has_value = false;
    if (const size_t eq = name.find('='); name.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = name.substr(eq + 1);  // --flag=value
      name = name.substr(0, eq);
      has_value = true;
    }
    if (name == "--help" || name == "-h") {
      flags.help = true;
      continue;
    }
    auto take_value = [&]() -> bool {
      if (has_value) return true;
      if (i + 1 >= args.size()) return false;
      value = args[++i];
      return true;
    };
    auto integer = [&](int64_t min, int64_t max, int64_t* out) -> Status {
      if (!take_value()) {
        return Status::InvalidArgument(name + " needs a value: " + name + " N");
      }
      if (!ParseInt(value, min, max, out)) {
        return Status::InvalidArgument(name + " " + value + " is not a whole number in [" +
                                       std::to_string(min) + ", " + std::to_string(max) + "]");
      }
      return Status::Ok();
    };
    int64_t n = 0;
    Status s;
    std::string* text_flag = name == "--listen"     ? &flags.listen
                             : name == "--data-dir" ? &flags.data_dir
                             : name == "--tls-cert" ? &flags.tls_cert
                             : name == "--tls-key"  ? &flags.tls_key
                             : name == "--tokens"   ? &flags.tokens_file
                                                    : nullptr;
    if (text_flag != nullptr) {
      if (!take_value() || value.empty()) {
        return Status::InvalidArgument(name + " needs a value: " + name +
                                       (name == "--listen" ? " HOST:PORT"
                                        : name == "--data-dir" ? " DIR"
                                                               : " FILE"));
      }
      *text_flag = value;
      continue;
    } else if (name == "--store-sync") {
      if (!take_value() || (value != "full" && value != "normal")) {
        return Status::InvalidArgument("--store-sync needs full (fsync every commit, the default) or "
                                       "normal (survives a process crash, not a power cut)");
      }
      flags.fsync_every_commit = value == "full";
      continue;
    } else if (name == "--insecure" || name == "--reflection") {
      if (has_value) return Status::InvalidArgument(name + " takes no value");
      (name == "--insecure" ? flags.insecure : flags.reflection) = true;
      continue;
    } else if (name == "--workers") {
      if ((s = integer(1, 1024, &n)).ok()) flags.workers = static_cast<int>(n);
    } else if (name == "--job-nice") {
      if ((s = integer(0, 19, &n)).ok()) flags.job_nice = static_cast<int>(n);
    } else if (name == "--threads") {
      if ((s = integer(0, kIntMax, &n)).ok()) flags.threads = static_cast<int>(n);
    } else if (name == "--max-queued") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_queued = n;
    } else if (name == "--max-particles") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_particles = n;
    } else if (name == "--max-steps") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_steps = n;
    } else if (name == "--max-job-memory") {
      if ((s = integer(1, int64_t{1} << 40, &n)).ok()) flags.max_job_memory_mib = n;
    } else if (name == "--max-interruptions") {
      if ((s = integer(0, 1000, &n)).ok()) flags.max_interruptions = static_cast<int>(n);
    } else if (name == "--retain-days") {
      if ((s = integer(0, 36500, &n)).ok()) flags.retain_days = static_cast<int>(n);
    } else if (name == "--checkpoint-minutes") {
      char* end = nullptr;
      const double m = take_value() ? std::strtod(value.c_str(), &end) : -1.0;
      if (end == nullptr || end == value.c_str() || *end != '\0' || !(m >= 0 && m <= 1e6)) {
        return Status::InvalidArgument("--checkpoint-minutes needs a number of minutes in [0, 1e6] "
                                       "(e.g. 10 or 0.5; 0: no checkpoints), not '" + value + "'");
      }
      flags.checkpoint_minutes = m;
    } else if (name == "--test-checkpoint-steps") {
      if ((s = integer(0, kInt64Max, &n)).ok()) flags.test_checkpoint_steps = n;
    } else if (name == "--test-hold-after-checkpoint") {
      if (!take_value() || (value != "filling" && value != "settling" && value != "discharging")) {
        return Status::InvalidArgument(name + " needs filling, settling or discharging");
      }
      flags.test_hold_after_checkpoint = value;
    } else {
      return Status::InvalidArgument("unknown flag " + args[i] + "; see hxdemd --help");
    }
    if (!s.ok()) return s;
  }
  if (flags.listen.find(':') == std::string::npos) {
    return Status::InvalidArgument("listen address " + flags.listen +
                                   " has no port: use HOST:PORT, e.g. 127.0.0.1:50051 (port 0: any "
                                   "free port)");
  }
  if (flags.tls_cert.empty() != flags.tls_key.empty()) {
    return Status::InvalidArgument(
        "TLS needs both --tls-cert FILE and --tls-key FILE; give both, or neither for plain text");
  }
  return flags;
}

std::string DaemonFlags::TokensPath() const {
  return tokens_file.empty() ? data_dir + "/tokens" : tokens_file;
}

bool IsLoopbackListen(const std::string& listen) {
  const std::string host = listen.substr(0, listen.rfind(':'));
  return host == "localhost" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

Status CheckExposure(const DaemonFlags& flags, bool have_tokens) {
  if (IsLoopbackListen(flags.listen) || flags.insecure) return Status::Ok();
  const bool tls = !flags.tls_cert.empty();
  if (tls && have_tokens) return Status::Ok();
  std::string missing = !tls && !have_tokens ? "TLS and tokens" : !tls ? "TLS" : "tokens";
  return Status::FailedPrecondition(
      "refusing to listen on " + flags.listen + " without " + missing +
      ": anyone who reaches the port could read and cancel every job. Add --tls-cert/--tls-key "
      "and a token (`hxdemd token add NAME --role admin`), listen on 127.0.0.1, or pass "
      "--insecure on a network you trust");
}

Result<TokenCommand> ParseTokenCommand(const std::vector<std::string>& args,
                                       const std::function<const char*(const char*)>& getenv) {
  TokenCommand cmd;
  std::string data_dir = DaemonFlags{}.data_dir;
  if (const char* env = getenv("HXDEM_DATA_DIR"); env && *env) data_dir = env;
  const char* usage =
      "usage: hxdemd token add NAME [--role user|admin] | token list | token remove NAME "
      "[--data-dir DIR | --tokens FILE]";
  std::vector<std::string> positionals;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--role" || a == "--data-dir" || a == "--tokens") {
      if (i + 1 >= args.size() || args[i + 1].empty()) {
        return Status::InvalidArgument(a + " needs a value; " + usage);
      }
      const std::string& v = args[++i];
      (a == "--role" ? cmd.role : a == "--data-dir" ? data_dir : cmd.tokens_file) = v;
    } else if (a.rfind("--", 0) == 0) {
      return Status::InvalidArgument("unknown option " + a + "; " + usage);
    } else {
      positionals.push_back(a);
    }
  }
  if (positionals.empty()) return Status::InvalidArgument(usage);
  cmd.action = positionals[0];
  const bool named = cmd.action == "add" || cmd.action == "remove";
  if (!named && cmd.action != "list") {
    return Status::InvalidArgument("unknown token action " + cmd.action + "; " + usage);
  }
  if (positionals.size() != (named ? 2u : 1u)) return Status::InvalidArgument(usage);
  if (named) cmd.name = positionals[1];
  if (cmd.role != "user" && cmd.role != "admin") {
    return Status::InvalidArgument("--role " + cmd.role + " is not a role: use user or admin");
  }
  if (cmd.tokens_file.empty()) cmd.tokens_file = data_dir + "/tokens";
  return cmd;
}

}  // namespace hxdem::server
