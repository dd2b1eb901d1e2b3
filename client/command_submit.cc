// `hxdem submit CASE.json`: read the case, queue it, optionally follow it.

#include <chrono>
#include <iterator>
#include <optional>
#include <thread>

#include "client/commands.h"
#include "client/job_format.h"
#include "client/request_id.h"

namespace hxdem::cli {
namespace {

// UNAVAILABLE is retried with the SAME request id, so a submit whose reply was
// lost cannot queue a second run. Delays are short: a server that is really
// down should be reported within a few seconds.
constexpr std::chrono::milliseconds kRetryDelays[] = {std::chrono::milliseconds(250),
                                                      std::chrono::milliseconds(500),
                                                      std::chrono::milliseconds(1000)};

// Unary `rpc` with UNAVAILABLE retried (same request, so the same request id).
template <typename Request, typename Response>
grpc::Status WithRetries(Session& session,
                         grpc::Status (hxdem::v1::Simulations::Stub::*rpc)(grpc::ClientContext*, const Request&,
                                                                           Response*),
                         const Request& request, Response* response) {
  // Retries of a refused connection report a vaguer reason ("handshaker
  // shutdown") than the first try ("connection refused"): keep the first.
  std::optional<grpc::Status> first_unavailable;
  for (size_t attempt = 0;; ++attempt) {
    grpc::Status status = session.Unary(rpc, request, response);
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) return status;
    if (!first_unavailable) first_unavailable = status;
    if (attempt >= std::size(kRetryDelays)) return *first_unavailable;
    std::this_thread::sleep_for(kRetryDelays[attempt]);
  }
}

// `hxdem submit CASE --sweep F=V1,V2 ...`: the product as one group.
CommandStatus SubmitSweep(const SubmitArgs& args, hxdem::v1::SubmitSweepRequest request, Session& session,
                          const Io& io) {
  for (const SweepArg& sweep : args.sweeps) {
    hxdem::v1::SweepAxis* axis = request.add_axes();
    axis->set_field(sweep.field);
    for (const std::string& v : sweep.values) axis->add_values(v);
  }
  hxdem::v1::JobGroup group;
  const grpc::Status status = WithRetries(session, &hxdem::v1::Simulations::Stub::SubmitSweep, request, &group);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kSubmit, "submit the sweep of " + args.case_path);
  io.out << group.id() << '\n';
  io.out.flush();
  io.err << "hxdem: group " << group.id() << " of " << group.members_size() << " jobs (request id "
         << group.request_id() << ")";
  if (!args.watch) io.err << "; follow it with `hxdem watch --group " << group.id() << "`";
  io.err << '\n';
  if (!args.watch) return {};
  return WatchGroupUntilDone(group.id(), session, io);
}

}  // namespace

CommandStatus RunSubmit(const SubmitArgs& args, Session& session, const Io& io) {
  hxdem::v1::SubmitJobRequest request;
  CliResult<hxdem::v1::Case> loaded = LoadCase(args.case_path);
  if (!loaded.ok()) return loaded.error();
  *request.mutable_case_() = std::move(loaded).value();
  // Range checks are left to the server: its limits (--max-particles) are the
  // ones that count, and it reports every violation in BadRequest details.
  for (const Label& l : args.labels) (*request.mutable_labels())[l.first] = l.second;
  request.set_priority(args.priority.value_or(0));
  request.set_request_id(args.request_id.empty() ? NewRequestId() : args.request_id);
  if (!args.sweeps.empty()) {
    hxdem::v1::SubmitSweepRequest sweep;
    *sweep.mutable_case_() = request.case_();
    *sweep.mutable_labels() = request.labels();
    sweep.set_priority(request.priority());
    sweep.set_request_id(request.request_id());
    return SubmitSweep(args, std::move(sweep), session, io);
  }

  hxdem::v1::Job job;
  const grpc::Status status = WithRetries(session, &hxdem::v1::Simulations::Stub::SubmitJob, request, &job);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kSubmit, "submit " + args.case_path);

  io.out << job.id() << '\n';
  io.out.flush();
  io.err << "hxdem: job " << job.id() << " is " << JobStateName(job.state()) << " (request id "
         << job.request_id() << ")";
  if (!args.watch) io.err << "; follow it with `hxdem watch " << job.id() << "`";
  io.err << '\n';
  if (!args.watch) return {};
  return WatchUntilDone(job.id(), session, io);
}

}  // namespace hxdem::cli
