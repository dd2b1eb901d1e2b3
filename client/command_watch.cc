// `hxdem watch ID`: follow a job's progress until it ends.

#include <algorithm>
#include <chrono>
#include <thread>

#include "client/commands.h"
#include "client/job_format.h"
#include "client/progress_bar.h"

namespace hxdem::cli {
namespace {

double NowSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// What the bar shows for a whole Job (sent first, on state changes and last).
ProgressSnapshot SnapshotOfJob(const hxdem::v1::Job& job) {
  if (job.has_progress()) return ToSnapshot(job.progress());
  ProgressSnapshot s;
  s.phase = job.state() == hxdem::v1::JOB_STATE_QUEUED ? "queued" : PhaseName(hxdem::v1::PHASE_UNSPECIFIED);
  return s;
}

// The command's outcome for a job that has ended.
CommandStatus Outcome(const hxdem::v1::Job& job, ProgressBar* bar) {
  switch (job.state()) {
    case hxdem::v1::JOB_STATE_SUCCEEDED: {
      std::string msg = "job " + job.id() + " SUCCEEDED";
      if (job.finished_unix_ms() > 0 && job.started_unix_ms() > 0) {
        msg += " in " + FormatDuration((job.finished_unix_ms() - job.started_unix_ms()) / 1000.0);
      }
      bar->Finish(msg + "; see `hxdem results " + job.id() + "`");
      return {};
    }
    case hxdem::v1::JOB_STATE_FAILED:
      bar->Finish("");
      return CliError{ExitCode::kJobFailed,
                      "job " + job.id() + " FAILED: " + (job.error().empty() ? "no reason given" : job.error())};
    case hxdem::v1::JOB_STATE_CANCELLED:
      bar->Finish("");
      return CliError{ExitCode::kJobCancelled, "job " + job.id() + " was CANCELLED"};
    default:
      bar->Finish("");
      return CliError{ExitCode::kServerError, "the watch of job " + job.id() + " ended while the job is " +
                                                  JobStateName(job.state()) + "; run `hxdem watch " + job.id() +
                                                  "` again"};
  }
}

}  // namespace

// Reconnecting after the server went away (a restart): waits of 0.5, 1, 2,
// 4, 8, 8, ... s, for at most kReconnectFor in a row.
constexpr double kFirstRetryDelay = 0.5;
constexpr double kMaxRetryDelay = 8.0;
constexpr double kReconnectFor = 300.0;

CommandStatus WatchUntilDone(const std::string& job_id, Session& session, const Io& io) {
  ProgressBar bar(io.out, io.out_is_terminal);
  double delay = kFirstRetryDelay;
  double outage_since = -1;  // NowSeconds() when the server was lost; < 0: connected
  for (;;) {
    grpc::ClientContext ctx;
    session.PrepareStream(&ctx);
    hxdem::v1::WatchJobRequest request;
    request.set_job_id(job_id);
    std::unique_ptr<grpc::ClientReader<hxdem::v1::JobEvent>> reader =
        session.stub().WatchJob(&ctx, request);

    hxdem::v1::Job last;  // the latest whole Job seen on this stream
    bool have_job = false;
    hxdem::v1::JobEvent event;
    while (reader->Read(&event)) {
      if (outage_since >= 0) {
        io.err << "hxdem: reconnected to " << session.address() << "; following job " << job_id << " again\n";
        outage_since = -1;
        delay = kFirstRetryDelay;
      }
      if (event.has_job()) {
        last = event.job();
        have_job = true;
        if (IsTerminal(last.state())) break;
        bar.Update(SnapshotOfJob(last), NowSeconds());
      } else if (event.has_progress()) {
        bar.Update(ToSnapshot(event.progress()), NowSeconds());
      }
    }
    if (have_job && IsTerminal(last.state())) {
      ctx.TryCancel();  // the server ends the stream itself; do not wait on it
      (void)reader->Finish();
      return Outcome(last, &bar);
    }
    const grpc::Status status = reader->Finish();
    // UNAVAILABLE: the server stopped (its jobs re-queue) or is not back yet;
    // CANCELLED: a server shutting down cancels the calls still open (this
    // client cancels only after the terminal Job). The job lives on in the
    // server's store, so wait for the server and carry on.
    if (status.error_code() == grpc::StatusCode::UNAVAILABLE ||
        status.error_code() == grpc::StatusCode::CANCELLED) {
      const double now = NowSeconds();
      if (outage_since < 0) {
        outage_since = now;
        bar.Finish("");
        io.err << "hxdem: lost " << session.address() << " (" << status.error_message()
               << "); reconnecting with backoff for up to " << FormatDuration(kReconnectFor)
               << " (Ctrl-C stops watching, not the job)\n";
      }
      if (now - outage_since < kReconnectFor) {
        std::this_thread::sleep_for(std::chrono::duration<double>(delay));
        delay = std::min(2 * delay, kMaxRetryDelay);
        continue;
      }
    }
    bar.Finish("");
    if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "watch job " + job_id);

    // The stream ended cleanly without a terminal Job: ask once more.
    hxdem::v1::Job job;
    const grpc::Status got = LookUpJob(session, job_id, &job);
    if (!got.ok()) return session.ErrorFrom(got, RpcKind::kOther, "look up job " + job_id);
    return Outcome(job, &bar);
  }
}

CommandStatus RunWatch(const WatchArgs& args, Session& session, const Io& io) {
  if (!args.group.empty()) return WatchGroupUntilDone(args.group, session, io);
  return WatchUntilDone(args.job_id, session, io);
}

}  // namespace hxdem::cli
