// Command-line parsing for `hxdem`: argv in, a typed CommandLine out.
//
// Parsing is pure (no I/O, no environment reads: the HXDEM_SERVER value is
// passed in) so that every rule here is unit-tested. Any problem is a
// CliError with ExitCode::kUsage whose message names the offending argument
// and what to write instead.
//
// Grammar: hxdem [--server HOST:PORT] [--token T] [--ca FILE] COMMAND [ARGS] [OPTIONS]
//   Options may appear before or after positionals, as `--name value` or
//   `--name=value`; `--server`, `--token` and `--ca` are accepted anywhere; `-h`/`--help` anywhere
//   asks for help on the command; `--` ends option parsing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "client/cli_error.h"

namespace hxdem::cli {

inline constexpr char kDefaultServer[] = "127.0.0.1:50051";

using Label = std::pair<std::string, std::string>;  // key, value

struct HelpArgs {
  std::string topic;  // command to explain; empty: the overview
};

// One --sweep FIELD=V1,V2,...: a case field (dotted JSON names) and its values.
struct SweepArg {
  std::string field;
  std::vector<std::string> values;  // as typed; the server parses them as the field's type
};

struct SubmitArgs {
  std::string case_path;
  std::vector<Label> labels;
  std::optional<int32_t> priority;
  std::string request_id;  // empty: the client generates one
  bool watch = false;
  std::vector<SweepArg> sweeps;  // non-empty: submit the product as one group (SubmitSweep)
};

struct ListArgs {
  std::string state;  // as typed; mapped to the proto enum by the command
  std::vector<Label> labels;
  int32_t page_size = 0;  // 0: the server's default
  std::string page_token;
  bool all = false;  // follow next_page_token to the end
  std::string group;  // non-empty: the member jobs of this group (no other filter)
};

struct StatusArgs {
  std::string job_id;
};

// watch and cancel act on one job, or with --group on every job of a group.
struct WatchArgs {
  std::string job_id;
  std::string group;  // exactly one of job_id and group is set
};

struct CancelArgs {
  std::string job_id;
  std::string group;  // exactly one of job_id and group is set
};

struct DeleteArgs {
  std::string job_id;
};

struct InfoArgs {};

enum class OutputFormat { kTable, kJson, kCsv };

struct ResultsArgs {
  std::string job_id;
  OutputFormat format = OutputFormat::kTable;
};

struct FetchArgs {
  std::string job_id;
  std::string out_path;  // final file; the download goes to out_path + ".part"
};

struct ValidateArgs {
  std::string case_path;
  std::vector<SweepArg> sweeps;  // non-empty: check every variant of this sweep
};

// A result to report on: a local results.h5 or hxdem-run output directory
// (when the path exists), else a job id on the server.
struct ReportArgs {
  std::string source;
  std::string out_dir;
};

struct CompareArgs {
  std::vector<std::string> sources;  // two or more, each as in ReportArgs; or none with `group`
  std::string out_dir;
  std::string group;  // non-empty: the group's SUCCEEDED jobs, named by their swept values
};

using CommandArgs = std::variant<HelpArgs, SubmitArgs, ListArgs, StatusArgs, WatchArgs, CancelArgs,
                                 ResultsArgs, FetchArgs, ValidateArgs, DeleteArgs, InfoArgs, ReportArgs,
                                 CompareArgs>;

struct CommandLine {
  std::string server;  // HOST:PORT, resolved: --server, then HXDEM_SERVER, then the default
  std::string token;   // bearer token: --token, then HXDEM_TOKEN; "" = none
  std::string ca;      // PEM CA file to trust (TLS): --ca, then HXDEM_CA; "" = plain text
  CommandArgs args;
};

// The environment variables the client reads, each null when unset.
struct ClientEnv {
  const char* server = nullptr;  // HXDEM_SERVER
  const char* token = nullptr;   // HXDEM_TOKEN
  const char* ca = nullptr;      // HXDEM_CA
};

// Parses argv[1..] (program name excluded).
CliResult<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const ClientEnv& env);
// The same with only HXDEM_SERVER (null when unset).
CliResult<CommandLine> ParseCommandLine(const std::vector<std::string>& args, const char* env_server);

// Checks HOST:PORT (port 1..65535; IPv6 hosts in brackets): ok, or a usage
// error naming the problem.
CommandStatus CheckServerAddress(const std::string& address);

// Parses "key=value" (key non-empty). Returns nullopt on a malformed label.
std::optional<Label> ParseLabel(const std::string& text);

// Parses "field=v1,v2,..." (field and every value non-empty), or a usage
// error naming the problem.
CliResult<SweepArg> ParseSweep(const std::string& text);

}  // namespace hxdem::cli
