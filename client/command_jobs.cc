// `hxdem status`, `hxdem list`, `hxdem cancel`: one unary call each.

#include <string>
#include <vector>

#include "client/commands.h"
#include "client/job_format.h"

namespace hxdem::cli {
namespace {

using Stub = hxdem::v1::Simulations::Stub;

}  // namespace

grpc::Status LookUpJob(Session& session, const std::string& job_id, hxdem::v1::Job* job) {
  hxdem::v1::GetJobRequest request;
  request.set_job_id(job_id);
  return session.Unary(&Stub::GetJob, request, job);
}

CommandStatus RunStatus(const StatusArgs& args, Session& session, const Io& io) {
  hxdem::v1::Job job;
  const grpc::Status status = LookUpJob(session, args.job_id, &job);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "look up job " + args.job_id);
  io.out << FormatJobDetail(job);
  return {};
}

CommandStatus RunList(const ListArgs& args, Session& session, const Io& io) {
  if (!args.group.empty()) return RunListGroup(args.group, session, io);
  hxdem::v1::ListJobsRequest request;
  if (!args.state.empty()) {
    const std::optional<hxdem::v1::JobState> state = ParseJobState(args.state);
    if (!state) {
      return CliError::Usage("--state must be one of " + JobStateChoices() + ", got '" + args.state + "'");
    }
    request.set_state(*state);
  }
  for (const Label& l : args.labels) (*request.mutable_labels())[l.first] = l.second;
  request.set_page_size(args.page_size);
  request.set_page_token(args.page_token);

  std::vector<hxdem::v1::Job> jobs;
  std::string next_token;
  // --all follows the tokens to the last page; otherwise one page.
  for (;;) {
    hxdem::v1::ListJobsResponse response;
    const grpc::Status status = session.Unary(&Stub::ListJobs, request, &response);
    if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "list jobs");
    jobs.insert(jobs.end(), response.jobs().begin(), response.jobs().end());
    next_token = response.next_page_token();
    if (!args.all || next_token.empty()) break;
    request.set_page_token(next_token);
  }
  if (jobs.empty()) {
    io.err << "hxdem: no jobs match\n";
    return {};
  }
  io.out << FormatJobTable(jobs);
  if (!next_token.empty()) {
    io.err << "hxdem: more jobs: `hxdem list --page-token " << next_token << "` (same filters), or --all\n";
  }
  return {};
}

CommandStatus RunCancel(const CancelArgs& args, Session& session, const Io& io) {
  if (!args.group.empty()) return RunCancelGroup(args.group, session, io);
  hxdem::v1::CancelJobRequest request;
  request.set_job_id(args.job_id);
  hxdem::v1::Job job;
  const grpc::Status status = session.Unary(&Stub::CancelJob, request, &job);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "cancel job " + args.job_id);
  if (job.state() == hxdem::v1::JOB_STATE_CANCELLED) {
    io.out << "job " << job.id() << " CANCELLED\n";
  } else if (IsTerminal(job.state())) {
    io.out << "job " << job.id() << " had already finished: " << JobStateName(job.state()) << '\n';
  } else {
    io.out << "job " << job.id() << " cancel requested; it is " << JobStateName(job.state())
           << " and stops within about a second\n";
  }
  return {};
}

CommandStatus RunDelete(const DeleteArgs& args, Session& session, const Io& io) {
  hxdem::v1::DeleteJobRequest request;
  request.set_job_id(args.job_id);
  hxdem::v1::DeleteJobResponse response;
  const grpc::Status status = session.Unary(&Stub::DeleteJob, request, &response);
  if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
    return CliError{ExitCode::kUsage, status.error_message()};
  }
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "delete job " + args.job_id);
  io.out << "job " << response.job_id() << " deleted (" << response.freed_bytes()
         << " bytes of result files freed)\n";
  return {};
}

CommandStatus RunInfo(const InfoArgs&, Session& session, const Io& io) {
  hxdem::v1::ServerInfo info;
  const grpc::Status status =
      session.Unary(&Stub::GetServerInfo, hxdem::v1::GetServerInfoRequest(), &info);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "read the server's status");
  auto mib = [](int64_t bytes) {
    return bytes < (10 << 20) ? std::to_string((bytes + 512) >> 10) + " KiB"
                              : std::to_string((bytes + (1 << 19)) >> 20) + " MiB";
  };
  io.out << "server:        " << session.address() << " (hxdemd " << info.version() << ")\n";
  io.out << "you:           "
         << (info.tokens_required() ? info.caller() + (info.caller_is_admin() ? " (admin)" : " (user)")
                                    : std::string("no tokens on this server: every caller is admin"))
         << '\n';
  io.out << "disk:          " << mib(info.data_bytes()) << " used by the data directory, "
         << mib(info.free_bytes()) << " free\n";
  io.out << "jobs:         ";
  for (const char* state : {"QUEUED", "RUNNING", "SUCCEEDED", "FAILED", "CANCELLED"}) {
    const auto it = info.jobs_by_state().find(state);
    io.out << ' ' << state << ' ' << (it == info.jobs_by_state().end() ? 0 : it->second);
  }
  io.out << '\n';
  io.out << "limits:        " << info.max_particles() << " particles, " << info.max_steps()
         << " steps, " << mib(info.max_job_memory()) << " estimated peak memory per job, "
         << info.max_queued() << " queued jobs\n";
  io.out << "interruptions: a job is FAILED after " << info.max_interruptions()
         << " server deaths since its last checkpoint\n";
  io.out << "retention:     "
         << (info.retain_days() > 0 ? "finished jobs deleted after " + std::to_string(info.retain_days()) + " days"
                                    : std::string("finished jobs kept"))
         << '\n';
  return {};
}

CliError NotReadyError(const std::string& job_id, const grpc::Status& refusal, Session& session) {
  hxdem::v1::Job job;
  if (!LookUpJob(session, job_id, &job).ok()) {
    return {ExitCode::kServerError, refusal.error_message()};
  }
  switch (job.state()) {
    case hxdem::v1::JOB_STATE_FAILED:
      return {ExitCode::kJobFailed, "job " + job_id + " FAILED, so it has no results: " + job.error()};
    case hxdem::v1::JOB_STATE_CANCELLED:
      return {ExitCode::kJobCancelled, "job " + job_id + " was CANCELLED, so it has no results"};
    default:
      return {ExitCode::kServerError, "job " + job_id + " is " + JobStateName(job.state()) +
                                          "; results are available once it has SUCCEEDED (wait with `hxdem watch " +
                                          job_id + "`)"};
  }
}

}  // namespace hxdem::cli
