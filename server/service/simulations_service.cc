#include "server/service/simulations_service.h"

#include <utility>

#include "server/service/download_reactor.h"
#include "server/service/grpc_status.h"
#include "server/service/job_proto.h"
#include "server/service/watch_reactor.h"

namespace hxdem::server {
namespace {

grpc::ServerUnaryReactor* Reply(grpc::CallbackServerContext* context, const grpc::Status& status) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(status);
  return reactor;
}

grpc::Status MissingJobId(const char* method) {
  return {grpc::StatusCode::INVALID_ARGUMENT,
          std::string(method) + " needs job_id: pass the id SubmitJob returned (\"j-...\")"};
}

}  // namespace

grpc::ServerUnaryReactor* SimulationsService::SubmitJob(grpc::CallbackServerContext* context,
                                                        const v1::SubmitJobRequest* request,
                                                        v1::Job* response) {
  return Reply(context, DoSubmitJob(*request, response));
}

grpc::Status SimulationsService::DoSubmitJob(const v1::SubmitJobRequest& request,
                                             v1::Job* response) {
  if (manager_->shutting_down()) return ShuttingDownStatus("submit the job again after the restart");
  std::vector<casefile::Violation> violations =
      casefile::ValidateCase(request.case_(), manager_->options().limits);
  if (!request.has_case_()) {
    violations.insert(violations.begin(),
                      {"case", "no case given: set SubmitJobRequest.case to the study to run"});
  }
  for (const auto& [key, value] : request.labels()) {
    if (key.empty()) {
      violations.push_back({"labels", "a label has an empty key (value \"" + value +
                                          "\"): give every label a non-empty key"});
    }
  }
  if (!violations.empty()) return InvalidCaseStatus(violations);

  // The queue limit applies to requests that would add a job. A retry of an
  // accepted request (same request_id) gets its job back even when the queue
  // is full; a request_id reused for another case is still refused by Submit.
  Result<std::optional<JobRecord>> existing = manager_->FindByRequestId(request.request_id());
  if (!existing.ok()) return ToGrpcStatus(existing.status());
  if (!existing->has_value()) {
    Result<int64_t> queued = manager_->CountQueued();
    if (!queued.ok()) return ToGrpcStatus(queued.status());
    if (queued.value() >= manager_->options().max_queued) {
      return QueueFullStatus(queued.value(), manager_->options().max_queued);
    }
  }
  const std::map<std::string, std::string> labels(request.labels().begin(),
                                                  request.labels().end());
  bool created = false;
  Result<JobRecord> record = manager_->Submit(request.case_(), labels, request.priority(),
                                              request.request_id(), &created);
  if (!record.ok()) return ToGrpcStatus(record.status());
  *response = JobToProto(record.value(), /*with_case=*/true);
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::GetJob(grpc::CallbackServerContext* context,
                                                     const v1::GetJobRequest* request,
                                                     v1::Job* response) {
  if (request->job_id().empty()) return Reply(context, MissingJobId("GetJob"));
  Result<v1::Job> job = manager_->GetJob(request->job_id(), /*with_case=*/true);
  if (job.ok()) *response = std::move(job.value());
  return Reply(context, ToGrpcStatus(job.status()));
}

grpc::ServerUnaryReactor* SimulationsService::ListJobs(grpc::CallbackServerContext* context,
                                                       const v1::ListJobsRequest* request,
                                                       v1::ListJobsResponse* response) {
  return Reply(context, DoListJobs(*request, response));
}

grpc::Status SimulationsService::DoListJobs(const v1::ListJobsRequest& request,
                                            v1::ListJobsResponse* response) {
  ListFilter filter;
  if (request.state() != v1::JOB_STATE_UNSPECIFIED) {
    filter.state = StateFromProto(request.state());
    if (!filter.state) {
      return {grpc::StatusCode::INVALID_ARGUMENT,
              "state " + std::to_string(request.state()) +
                  " is not a job state: use QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED"};
    }
  }
  filter.labels.insert(request.labels().begin(), request.labels().end());
  filter.page_size = request.page_size();
  filter.page_token = request.page_token();
  Result<ListPage> page = manager_->List(filter);
  if (!page.ok()) return ToGrpcStatus(page.status());
  for (const JobRecord& r : page->jobs) *response->add_jobs() = JobToProto(r, /*with_case=*/false);
  response->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::JobEvent>* SimulationsService::WatchJob(
    grpc::CallbackServerContext* /*context*/, const v1::WatchJobRequest* request) {
  const std::string id = request->job_id();
  auto* reactor = new WatchReactor([manager = manager_, id](JobWatcher* w) {
    manager->Unwatch(id, w);
  });
  if (id.empty()) {
    reactor->FinishWithError(MissingJobId("WatchJob"));
    return reactor;
  }
  Status s = manager_->Watch(id, reactor);
  if (!s.ok()) reactor->FinishWithError(ToGrpcStatus(s));
  return reactor;
}

grpc::ServerUnaryReactor* SimulationsService::CancelJob(grpc::CallbackServerContext* context,
                                                        const v1::CancelJobRequest* request,
                                                        v1::Job* response) {
  if (request->job_id().empty()) return Reply(context, MissingJobId("CancelJob"));
  Result<v1::Job> job = manager_->Cancel(request->job_id());
  if (job.ok()) *response = std::move(job.value());
  return Reply(context, ToGrpcStatus(job.status()));
}

Result<JobRecord> SimulationsService::SucceededJob(const std::string& id, const std::string& what) {
  Result<JobRecord> record = manager_->GetRecord(id);
  if (!record.ok()) return record.status();
  if (record->state != JobState::kSucceeded) {
    std::string hint = IsTerminal(record->state)
                           ? "; it will never have " + what
                           : "; wait for it to finish (WatchJob) and ask again";
    return Status::FailedPrecondition("job " + id + " is " + JobStateName(record->state) +
                                      ": only a SUCCEEDED job has " + what + hint);
  }
  return record;
}

grpc::ServerUnaryReactor* SimulationsService::GetResults(grpc::CallbackServerContext* context,
                                                         const v1::GetResultsRequest* request,
                                                         v1::JobResults* response) {
  return Reply(context, DoGetResults(*request, response));
}

grpc::Status SimulationsService::DoGetResults(const v1::GetResultsRequest& request,
                                              v1::JobResults* response) {
  if (request.job_id().empty()) return MissingJobId("GetResults");
  Result<JobRecord> record = SucceededJob(request.job_id(), "results");
  if (!record.ok()) return ToGrpcStatus(record.status());
  if (!MessageFromStoreJson(record->results_json, response)) {
    return ToGrpcStatus(Status::Internal("the stored results of job " + request.job_id() +
                                         " cannot be read; run the job again"));
  }
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::ArtifactChunk>* SimulationsService::DownloadArtifact(
    grpc::CallbackServerContext* /*context*/, const v1::DownloadArtifactRequest* request) {
  if (request->job_id().empty()) return DownloadReactor::Failed(MissingJobId("DownloadArtifact"));
  Result<JobRecord> record = SucceededJob(request->job_id(), "a result file");
  if (!record.ok()) return DownloadReactor::Failed(ToGrpcStatus(record.status()));
  v1::JobResults results;
  if (!MessageFromStoreJson(record->results_json, &results) || !results.has_artifact()) {
    return DownloadReactor::Failed(ToGrpcStatus(Status::Internal(
        "the stored artifact record of job " + request->job_id() + " cannot be read")));
  }
  return new DownloadReactor(record->artifact_path, results.artifact());
}

}  // namespace hxdem::server
