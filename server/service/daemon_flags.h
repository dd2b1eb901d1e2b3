// Command-line flags of hxdemd, with environment fallbacks.
//
// Precedence: a flag on the command line, then the environment variable
// (HXDEM_LISTEN, HXDEM_DATA_DIR), then the default.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hxdem/common/status.h"

namespace hxdem::server {

struct DaemonFlags {
  std::string listen = "127.0.0.1:50051";  // HOST:PORT; port 0 picks a free port
  std::string data_dir = "var/hxdem";      // jobs.sqlite, tokens and jobs/<id>/ live here
  int workers = 1;                         // jobs run at once
  // A job's engine threads run this many nice levels below the server's
  // RPC and committer threads (JobManagerOptions::job_nice); 0: the same.
  int job_nice = 0;
  int threads = -1;  // engine threads per job; 0: all cores; -1: the case's (default all cores)
  int64_t max_queued = 1000;               // QUEUED jobs accepted at most
  int64_t max_particles = 200000;          // largest estimated particle count of a case
  int64_t max_steps = 50'000'000;          // largest estimated step count of a case
  int64_t max_job_memory_mib = 0;          // largest estimated peak memory [MiB]; 0: half the machine's
  // true: every commit is fsynced (SQLite synchronous=FULL; survives power
  // loss); false (--store-sync normal): WAL synchronous=NORMAL, which survives
  // any process crash but may lose the last commits on power loss.
  bool fsync_every_commit = true;
  int max_interruptions = 3;  // a job the server died under this often is FAILED; 0: no cap
  int retain_days = 0;        // delete finished jobs older than this; 0: keep them
  double checkpoint_minutes = 10.0;  // a running job's checkpoint every so many minutes; 0: none
  // Tests only (not in --help): a checkpoint every N steps too, and a hold
  // after the first checkpoint of a phase (RunJobOptions::hold_after_checkpoint).
  int64_t test_checkpoint_steps = 0;
  std::string test_hold_after_checkpoint;
  std::string tls_cert;     // PEM certificate chain; with tls_key: serve TLS
  std::string tls_key;      // PEM private key of tls_cert
  std::string tokens_file;  // bearer tokens; "" = <data_dir>/tokens
  bool insecure = false;    // allow a non-loopback address without TLS and tokens
  bool reflection = false;  // serve grpc.reflection.v1alpha (off by default)
  bool help = false;        // --help: print DaemonUsage() and exit 0

  // tokens_file, or its default beside the job database.
  std::string TokensPath() const;
};

// `hxdemd token add NAME --role user|admin`, `hxdemd token list`,
// `hxdemd token remove NAME`: managing the tokens file without a server.
struct TokenCommand {
  std::string action;  // "add", "list" or "remove"
  std::string name;    // add, remove
  std::string role = "user";
  std::string tokens_file;  // as DaemonFlags::TokensPath()
};

// Whether `listen` (HOST:PORT) names a loopback host: 127.0.0.0/8,
// localhost or [::1].
bool IsLoopbackListen(const std::string& listen);

// The rule for exposing the server beyond this machine: a non-loopback
// address needs TLS and at least one token, or --insecure. The message names
// what is missing and how to add it; Ok otherwise.
Status CheckExposure(const DaemonFlags& flags, bool have_tokens);

// Parses the arguments after `hxdemd token` (HXDEM_DATA_DIR read via getenv).
Result<TokenCommand> ParseTokenCommand(const std::vector<std::string>& args,
                                       const std::function<const char*(const char*)>& getenv);

// Reads the environment through `getenv` (std::getenv in hxdemd, a map in
// tests). Unknown flags, missing or malformed values, and values out of range
// are kInvalidArgument naming the flag and the accepted values.
Result<DaemonFlags> ParseDaemonFlags(const std::vector<std::string>& args,
                                     const std::function<const char*(const char*)>& getenv);

// The --help text.
std::string DaemonUsage();

}  // namespace hxdem::server
