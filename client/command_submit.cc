// `hxdem submit CASE.json`: read the case, queue it, optionally follow it.

#include <chrono>
#include <iterator>
#include <optional>
#include <thread>

#include "commands.h"
#include "job_format.h"
#include "request_id.h"

namespace hxdem::cli {
namespace {

// UNAVAILABLE is retried with the SAME request id, so a submit whose reply was
// lost cannot queue a second run. Delays are short: a server that is really
// down should be reported within a few seconds.
constexpr std::chrono::milliseconds kRetryDelays[] = {std::chrono::milliseconds(250),
                                                      std::chrono::milliseconds(500),
                                                      std::chrono::milliseconds(1000)};

}  // namespace

CommandStatus RunSubmit(const SubmitArgs& args, Session& session, const Io& io) {
  hxdem::v1::SubmitJobRequest request;
  if (CommandStatus s = LoadCase(args.case_path, request.mutable_case_())) return s;
  // Range checks are left to the server: its limits (--max-particles) are the
  // ones that count, and it reports every violation in BadRequest details.
  for (const Label& l : args.labels) (*request.mutable_labels())[l.first] = l.second;
  request.set_priority(args.priority.value_or(0));
  request.set_request_id(args.request_id.empty() ? NewRequestId() : args.request_id);

  hxdem::v1::Job job;
  grpc::Status status;
  // Retries of a refused connection report a vaguer reason ("handshaker
  // shutdown") than the first try ("connection refused"): keep the first.
  std::optional<grpc::Status> first_unavailable;
  for (size_t attempt = 0;; ++attempt) {
    status = session.Unary(&hxdem::v1::Simulations::Stub::SubmitJob, request, &job);
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) break;
    if (!first_unavailable) first_unavailable = status;
    if (attempt >= std::size(kRetryDelays)) {
      status = *first_unavailable;
      break;
    }
    std::this_thread::sleep_for(kRetryDelays[attempt]);
  }
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kSubmit, "submit " + args.case_path);

  io.out << job.id() << '\n';
  io.out.flush();
  io.err << "hxdem: job " << job.id() << " is " << JobStateName(job.state()) << " (request id "
         << job.request_id() << ")";
  if (!args.watch) io.err << "; follow it with `hxdem watch " << job.id() << "`";
  io.err << '\n';
  if (!args.watch) return std::nullopt;
  return WatchUntilDone(job.id(), session, io);
}

}  // namespace hxdem::cli
