// Command-line flags of hxdemd, with environment fallbacks.
//
// Precedence: a flag on the command line, then the environment variable
// (HXDEM_LISTEN, HXDEM_DATA_DIR), then the default.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hxdem/status.h"

namespace hxdem::server {

struct DaemonFlags {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free port
  std::string data_dir = "var/hxdem";      // jobs.sqlite and jobs/<id>/ live here
  int workers = 1;                         // jobs run at once
  int threads = -1;  // engine threads per job; 0: all cores; -1: the case's (default all cores)
  int64_t max_queued = 1000;               // QUEUED jobs accepted at most
  int64_t max_particles = 200000;          // largest estimated particle count of a case
  int64_t max_steps = 50'000'000;          // largest estimated step count of a case
  bool help = false;                       // --help: print DaemonUsage() and exit 0
};

// Reads the environment through `getenv` (std::getenv in hxdemd, a map in
// tests). Unknown flags, missing or malformed values, and values out of range
// are kInvalidArgument naming the flag and the accepted values.
Result<DaemonFlags> ParseDaemonFlags(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv);

// The --help text.
std::string DaemonUsage();

}  // namespace hxdem::server
