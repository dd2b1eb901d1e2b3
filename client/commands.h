// The `hxdem` subcommands. Each takes its parsed arguments, talks to the
// server through a Session (validate alone works offline) and writes its
// normal output to io.out. A command returns a CommandStatus: ok, or the
// CliError that main reports on stderr and turns into the exit code; no
// command exits the process or lets an exception escape.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "client/args.h"
#include "client/cli_error.h"
#include "client/grpc_session.h"
#include "hxdem/case/case_file.h"

namespace hxdem::cli {

struct Io {
  std::ostream& out;
  std::ostream& err;   // notes for a human (e.g. "queued job ..."); errors go back as CliError
  bool out_is_terminal = false;
};

// Prints the new job's id on stdout; with --watch then follows it like `watch`.
CommandStatus RunSubmit(const SubmitArgs& args, Session& session, const Io& io);
CommandStatus RunList(const ListArgs& args, Session& session, const Io& io);
CommandStatus RunStatus(const StatusArgs& args, Session& session, const Io& io);
CommandStatus RunCancel(const CancelArgs& args, Session& session, const Io& io);
CommandStatus RunDelete(const DeleteArgs& args, Session& session, const Io& io);
CommandStatus RunInfo(const InfoArgs& args, Session& session, const Io& io);
// Ends when the job does: ok for SUCCEEDED, kJobFailed (with the reason) or kJobCancelled.
CommandStatus RunWatch(const WatchArgs& args, Session& session, const Io& io);
CommandStatus RunResults(const ResultsArgs& args, Session& session, const Io& io);
CommandStatus RunFetch(const FetchArgs& args, Session& session, const Io& io);
// Offline: the same checks the server makes, with the default limits.
CommandStatus RunValidate(const ValidateArgs& args, Session& session, const Io& io);
// The report (figures + HTML) of a local result or a job, made by the Python
// package python/hxdem; a job's HDF5 file is fetched into the output directory
// first. `session` is used only for job ids.
CommandStatus RunReport(const ReportArgs& args, Session& session, const Io& io);
// One report comparing several results: RT profiles overlaid, summaries side by side.
CommandStatus RunCompare(const CompareArgs& args, Session& session, const Io& io);

// Shared by submit --watch and watch.
CommandStatus WatchUntilDone(const std::string& job_id, Session& session, const Io& io);

// The --group forms (command_group.cc). List: one row per member job with its
// swept values. Watch: polls until every member has finished; ok when all
// SUCCEEDED, else kJobFailed (any FAILED) or kJobCancelled. Cancel: every
// unfinished member.
CommandStatus RunListGroup(const std::string& group_id, Session& session, const Io& io);
CommandStatus WatchGroupUntilDone(const std::string& group_id, Session& session, const Io& io);
CommandStatus RunCancelGroup(const std::string& group_id, Session& session, const Io& io);
// GetGroup as one unary call.
grpc::Status LookUpGroupForCli(Session& session, const std::string& group_id, hxdem::v1::JobGroup* group);

// Reads and parses a case file (no range checks): kUsage when the file cannot
// be opened, kInvalidCase listing every parse problem.
CliResult<hxdem::v1::Case> LoadCase(const std::string& path);

// kInvalidCase: "PATH is not a valid case (N problems):" then one line each.
CliError InvalidCaseError(const std::string& path, const std::vector<casefile::Violation>& violations);

// GetJob for `job_id` as one unary call (deadline, fail fast).
grpc::Status LookUpJob(Session& session, const std::string& job_id, hxdem::v1::Job* job);

// When results or an artifact are refused (FAILED_PRECONDITION), looks the job
// up to say why in exit-code terms: kJobFailed with the reason, kJobCancelled,
// or kServerError naming the state and what to do.
CliError NotReadyError(const std::string& job_id, const grpc::Status& refusal, Session& session);

}  // namespace hxdem::cli
