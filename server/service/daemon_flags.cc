#include "server/service/daemon_flags.h"

#include <charconv>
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
  --max-queued N       refuse new jobs while N are queued (default 1000)
  --max-particles N    refuse cases estimated above N particles (default 200000)
  --max-steps N        refuse cases estimated above N time steps (default 50000000)
  --help               print this text

On start the server prints "hxdemd listening on HOST:PORT". SIGTERM or SIGINT stops it:
running jobs are put back in the queue and run again (from the start) after a restart.
Health checking (grpc.health.v1) and server reflection are enabled.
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
    if (name == "--listen" || name == "--data-dir") {
      if (!take_value() || value.empty()) {
        return Status::InvalidArgument(name + " needs a value: " +
                                       (name == "--listen" ? "--listen HOST:PORT"
                                                           : "--data-dir DIR"));
      }
      (name == "--listen" ? flags.listen : flags.data_dir) = value;
      continue;
    } else if (name == "--workers") {
      if ((s = integer(1, 1024, &n)).ok()) flags.workers = static_cast<int>(n);
    } else if (name == "--threads") {
      if ((s = integer(0, kIntMax, &n)).ok()) flags.threads = static_cast<int>(n);
    } else if (name == "--max-queued") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_queued = n;
    } else if (name == "--max-particles") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_particles = n;
    } else if (name == "--max-steps") {
      if ((s = integer(1, kInt64Max, &n)).ok()) flags.max_steps = n;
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
  return flags;
}

}  // namespace hxdem::server
