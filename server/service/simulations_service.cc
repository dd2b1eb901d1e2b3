#include "server/service/simulations_service.h"

#include <utility>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "hxdem/case/case_sweep.h"
#include "hxdem/common/sha256.h"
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

// The limits on a submission's labels (SubmitJob, SubmitSweep).
void AddLabelViolations(const google::protobuf::Map<std::string, std::string>& labels,
                        std::vector<casefile::Violation>* violations) {
  constexpr int kMaxLabels = 64;
  constexpr size_t kMaxLabelKey = 128, kMaxLabelValue = 1024;
  if (labels.size() > kMaxLabels) {
    violations->push_back({"labels", std::to_string(labels.size()) + " labels; at most " +
                                         std::to_string(kMaxLabels) + " are accepted"});
  }
  for (const auto& [key, value] : labels) {
    if (key.size() > kMaxLabelKey || value.size() > kMaxLabelValue) {
      violations->push_back({"labels", "a label key is at most " + std::to_string(kMaxLabelKey) +
                                           " bytes and a value at most " + std::to_string(kMaxLabelValue) +
                                           "; shorten label \"" + key.substr(0, 32) + "\""});
    }
    if (key.empty()) {
      violations->push_back({"labels", "a label has an empty key (value \"" + value +
                                           "\"): give every label a non-empty key"});
    }
  }
}

grpc::Status MissingGroupId(const char* method) {
  return {grpc::StatusCode::INVALID_ARGUMENT,
          std::string(method) + " needs group_id: pass the id SubmitSweep returned (\"g-...\")"};
}

}  // namespace

Result<JobRecord> SimulationsService::VisibleJob(const Caller& caller, const std::string& id) {
  Result<JobRecord> record = manager_->GetRecord(id);
  if (record.ok() && !caller.admin && record->owner != caller.name) return JobNotFound(id);
  return record;
}

grpc::ServerUnaryReactor* SimulationsService::SubmitJob(grpc::CallbackServerContext* context,
                                                        const v1::SubmitJobRequest* request,
                                                        v1::Job* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  if (!who.ok()) return Reply(context, who);
  if (grpc::Status refused = CheckSubmitJob(*request); !refused.ok()) return Reply(context, refused);
  // Answered from the committer thread once the job is written; the request
  // and response live until Finish.
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  const std::map<std::string, std::string> labels(request->labels().begin(), request->labels().end());
  manager_->Submit(request->case_(), labels, request->priority(), request->request_id(), caller.name,
                   [this, reactor, caller, request, response](Result<NewJobOutcome> outcome) {
                     reactor->Finish(SubmitJobReply(caller, *request, std::move(outcome), response));
                   });
  return reactor;
}

grpc::Status SimulationsService::CheckSubmitJob(const v1::SubmitJobRequest& request) {
  if (manager_->shutting_down()) return ShuttingDownStatus("submit the job again after the restart");
  std::vector<casefile::Violation> violations =
      casefile::ValidateCase(request.case_(), manager_->options().limits);
  if (!request.has_case_()) {
    violations.insert(violations.begin(),
                      {"case", "no case given: set SubmitJobRequest.case to the study to run"});
  }
  AddLabelViolations(request.labels(), &violations);
  if (!violations.empty()) return InvalidCaseStatus(violations);
  return grpc::Status::OK;
}

grpc::Status SimulationsService::SubmitJobReply(const Caller& caller, const v1::SubmitJobRequest& request,
                                                Result<NewJobOutcome> outcome, v1::Job* response) {
  if (!outcome.ok()) return ToGrpcStatus(outcome.status());
  switch (outcome->kind) {
    case NewJobOutcome::Kind::kQueueFull:
      return QueueFullStatus(outcome->queued, manager_->options().max_queued);
    case NewJobOutcome::Kind::kExisting:
      // request_ids are unique across the server; another user's must not
      // lead to (or reveal) their job. A retry of an accepted request gets
      // its job back, even when the queue is full.
      if (!caller.admin && outcome->job.owner != caller.name) {
        return {grpc::StatusCode::ALREADY_EXISTS, "request_id \"" + request.request_id() +
                                                      "\" is already in use on this server; use a new request_id"};
      }
      if (!outcome->same_case) return ToGrpcStatus(RequestIdReused(request.request_id(), outcome->job.id));
      break;
    case NewJobOutcome::Kind::kCreated:
      break;
  }
  // The case is the request's: the stored case_json is its canonical JSON
  // (kCreated), or has its hash (kExisting, same_case), so parsing it back
  // would give the same message at the price of a JSON parse per reply on
  // the committer thread, which every other submission waits for.
  *response = JobToProto(outcome->job, /*with_case=*/false);
  *response->mutable_case_() = request.case_();
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::GetJob(grpc::CallbackServerContext* context,
                                                     const v1::GetJobRequest* request,
                                                     v1::Job* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoGetJob(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoGetJob(const Caller& caller, const v1::GetJobRequest& request,
                                          v1::Job* response) {
  if (request.job_id().empty()) return MissingJobId("GetJob");
  Result<v1::Job> job = manager_->GetJob(request.job_id(), /*with_case=*/true);
  if (!job.ok()) return ToGrpcStatus(job.status());
  if (!caller.admin && job->owner() != caller.name) {
    return ToGrpcStatus(JobNotFound(request.job_id()));
  }
  // A sweep member: its group and its variant's values.
  Result<std::optional<JobGroupMembership>> group = manager_->GroupOfJob(request.job_id());
  if (!group.ok()) return ToGrpcStatus(group.status());
  if (group->has_value()) {
    v1::GroupMember member;
    if (!MessageFromStoreJson(group.value()->values_json, &member)) {
      return ToGrpcStatus(Status::Internal("the stored values of group " + group.value()->group_id + "'s job " +
                                           request.job_id() + " cannot be read"));
    }
    job->set_group_id(group.value()->group_id);
    *job->mutable_group_values() = std::move(*member.mutable_values());
  }
  *response = std::move(job.value());
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::ListJobs(grpc::CallbackServerContext* context,
                                                       const v1::ListJobsRequest* request,
                                                       v1::ListJobsResponse* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoListJobs(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoListJobs(const Caller& caller, const v1::ListJobsRequest& request,
                                            v1::ListJobsResponse* response) {
  ListFilter filter;
  if (!caller.admin) filter.owner = caller.name;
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
    grpc::CallbackServerContext* context, const v1::WatchJobRequest* request) {
  const std::string id = request->job_id();
  auto* reactor = new WatchReactor([manager = manager_, id](JobWatcher* w) {
    manager->Unwatch(id, w);
  });
  Caller caller;
  if (grpc::Status who = auth_->Identify(*context, &caller); !who.ok()) {
    reactor->FinishWithError(who);
    return reactor;
  }
  if (id.empty()) {
    reactor->FinishWithError(MissingJobId("WatchJob"));
    return reactor;
  }
  if (Result<JobRecord> visible = VisibleJob(caller, id); !visible.ok()) {
    reactor->FinishWithError(ToGrpcStatus(visible.status()));
    return reactor;
  }
  Status s = manager_->Watch(id, reactor);
  if (!s.ok()) reactor->FinishWithError(ToGrpcStatus(s));
  return reactor;
}

grpc::ServerUnaryReactor* SimulationsService::CancelJob(grpc::CallbackServerContext* context,
                                                        const v1::CancelJobRequest* request,
                                                        v1::Job* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoCancelJob(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoCancelJob(const Caller& caller,
                                             const v1::CancelJobRequest& request,
                                             v1::Job* response) {
  if (request.job_id().empty()) return MissingJobId("CancelJob");
  if (Result<JobRecord> visible = VisibleJob(caller, request.job_id()); !visible.ok()) {
    return ToGrpcStatus(visible.status());
  }
  Result<v1::Job> job = manager_->Cancel(request.job_id());
  if (!job.ok()) return ToGrpcStatus(job.status());
  *response = std::move(job.value());
  return grpc::Status::OK;
}

Result<JobRecord> SimulationsService::SucceededJob(const Caller& caller, const std::string& id,
                                                   const std::string& what) {
  Result<JobRecord> record = VisibleJob(caller, id);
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
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoGetResults(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoGetResults(const Caller& caller,
                                              const v1::GetResultsRequest& request,
                                              v1::JobResults* response) {
  if (request.job_id().empty()) return MissingJobId("GetResults");
  Result<JobRecord> record = SucceededJob(caller, request.job_id(), "results");
  if (!record.ok()) return ToGrpcStatus(record.status());
  if (!MessageFromStoreJson(record->results_json, response)) {
    return ToGrpcStatus(Status::Internal("the stored results of job " + request.job_id() +
                                         " cannot be read; run the job again"));
  }
  return grpc::Status::OK;
}

grpc::ServerWriteReactor<v1::ArtifactChunk>* SimulationsService::DownloadArtifact(
    grpc::CallbackServerContext* context, const v1::DownloadArtifactRequest* request) {
  Caller caller;
  if (grpc::Status who = auth_->Identify(*context, &caller); !who.ok()) {
    return DownloadReactor::Failed(who);
  }
  if (request->job_id().empty()) return DownloadReactor::Failed(MissingJobId("DownloadArtifact"));
  Result<JobRecord> record = SucceededJob(caller, request->job_id(), "a result file");
  if (!record.ok()) return DownloadReactor::Failed(ToGrpcStatus(record.status()));
  v1::JobResults results;
  if (!MessageFromStoreJson(record->results_json, &results) || !results.has_artifact()) {
    return DownloadReactor::Failed(ToGrpcStatus(Status::Internal(
        "the stored artifact record of job " + request->job_id() + " cannot be read")));
  }
  return new DownloadReactor(record->artifact_path, results.artifact());
}

grpc::ServerUnaryReactor* SimulationsService::DeleteJob(grpc::CallbackServerContext* context,
                                                        const v1::DeleteJobRequest* request,
                                                        v1::DeleteJobResponse* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoDeleteJob(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoDeleteJob(const Caller& caller,
                                             const v1::DeleteJobRequest& request,
                                             v1::DeleteJobResponse* response) {
  if (request.job_id().empty()) return MissingJobId("DeleteJob");
  if (Result<JobRecord> visible = VisibleJob(caller, request.job_id()); !visible.ok()) {
    return ToGrpcStatus(visible.status());
  }
  Result<int64_t> freed = manager_->Delete(request.job_id());
  if (!freed.ok()) return ToGrpcStatus(freed.status());
  response->set_job_id(request.job_id());
  response->set_freed_bytes(freed.value());
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::GetServerInfo(grpc::CallbackServerContext* context,
                                                            const v1::GetServerInfoRequest*,
                                                            v1::ServerInfo* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoGetServerInfo(caller, response) : who);
}

grpc::Status SimulationsService::DoGetServerInfo(const Caller& caller, v1::ServerInfo* response) {
  const JobManagerOptions& o = manager_->options();
  response->set_version(HXDEM_VERSION);
  Result<JobManager::DiskUse> disk = manager_->Disk();
  if (!disk.ok()) return ToGrpcStatus(disk.status());
  response->set_data_bytes(disk->data_bytes);
  response->set_free_bytes(disk->free_bytes);
  Result<std::map<JobState, int64_t>> counts = manager_->CountByState();
  if (!counts.ok()) return ToGrpcStatus(counts.status());
  for (const auto& [state, n] : counts.value()) (*response->mutable_jobs_by_state())[JobStateName(state)] = n;
  response->set_retain_days(o.retain_days);
  response->set_max_queued(o.max_queued);
  response->set_max_particles(o.limits.max_particles);
  response->set_max_steps(o.limits.max_steps);
  response->set_max_job_memory(o.limits.max_job_memory > 0 ? o.limits.max_job_memory
                                                           : casefile::DefaultMaxJobMemory());
  response->set_max_interruptions(o.max_interruptions);
  response->set_tokens_required(!auth_->open());
  response->set_caller(caller.name);
  response->set_caller_is_admin(caller.admin);
  return grpc::Status::OK;
}

// ---------------------------------------------------------------- groups

Result<GroupRecord> SimulationsService::VisibleGroup(const Caller& caller, const std::string& id) {
  Result<GroupRecord> record = manager_->GetGroup(id);
  if (record.ok() && !caller.admin && record->owner != caller.name) return GroupNotFound(id);
  return record;
}

grpc::Status SimulationsService::GroupToProto(const GroupRecord& record, v1::JobGroup* out) {
  // spec_json holds the axes, labels, priority and base case hash (see DoSubmitSweep).
  if (!MessageFromStoreJson(record.spec_json, out)) {
    return ToGrpcStatus(Status::Internal("the stored sweep of group " + record.id + " cannot be read"));
  }
  out->set_id(record.id);
  out->set_request_id(record.request_id);
  out->set_owner(record.owner);
  out->set_created_unix_ms(record.created_ms);
  out->clear_members();
  for (const GroupMemberRecord& m : record.members) {
    v1::GroupMember* member = out->add_members();
    if (!MessageFromStoreJson(m.values_json, member)) {
      return ToGrpcStatus(Status::Internal("the stored values of group " + record.id + "'s job " + m.job_id +
                                           " cannot be read"));
    }
    member->set_job_id(m.job_id);
    Result<v1::Job> job = manager_->GetJob(m.job_id, /*with_case=*/false);
    if (job.ok()) {
      *member->mutable_job() = std::move(job.value());
    } else if (job.status().code() != Status::Code::kNotFound) {  // NotFound: deleted since
      return ToGrpcStatus(job.status());
    }
  }
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::SubmitSweep(grpc::CallbackServerContext* context,
                                                          const v1::SubmitSweepRequest* request,
                                                          v1::JobGroup* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoSubmitSweep(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoSubmitSweep(const Caller& caller, const v1::SubmitSweepRequest& request,
                                               v1::JobGroup* response) {
  if (manager_->shutting_down()) return ShuttingDownStatus("submit the sweep again after the restart");
  std::vector<casefile::SweepAxis> axes;
  for (const v1::SweepAxis& a : request.axes()) {
    axes.push_back({a.field(), std::vector<std::string>(a.values().begin(), a.values().end())});
  }
  std::vector<casefile::SweepVariant> variants;
  std::vector<casefile::Violation> violations;
  if (!request.has_case_()) {
    violations.push_back({"case", "no case given: set SubmitSweepRequest.case to the base case of the sweep"});
  } else {
    // Every variant through the checks and limits of a single submission.
    casefile::SweepOrViolations sweep =
        casefile::ValidateSweep(request.case_(), axes, manager_->options().limits);
    if (sweep.ok()) {
      variants = std::move(sweep).value();
    } else {
      violations = sweep.error();
    }
  }
  AddLabelViolations(request.labels(), &violations);
  if (!violations.empty()) return InvalidCaseStatus(violations);

  // What makes two submissions "the same sweep": everything but the request id.
  v1::SubmitSweepRequest identity = request;
  identity.clear_request_id();
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    identity.SerializeToCodedStream(&coded);
  }

  Result<std::optional<GroupRecord>> existing = manager_->FindGroupByRequestId(request.request_id());
  if (!existing.ok()) return ToGrpcStatus(existing.status());
  auto others = [&](const GroupRecord& g) { return !caller.admin && g.owner != caller.name; };
  const grpc::Status taken(grpc::StatusCode::ALREADY_EXISTS,
                           "request_id \"" + request.request_id() +
                               "\" is already in use for a sweep on this server; use a new request_id");
  if (existing->has_value() && others(**existing)) return taken;
  if (!existing->has_value()) {
    Result<int64_t> queued = manager_->CountQueued();
    if (!queued.ok()) return ToGrpcStatus(queued.status());
    const int64_t limit = manager_->options().max_queued;
    if (queued.value() + static_cast<int64_t>(variants.size()) > limit) {
      return {grpc::StatusCode::RESOURCE_EXHAUSTED,
              "the sweep would queue " + std::to_string(variants.size()) + " jobs; " +
                  std::to_string(queued.value()) + " are queued and this server accepts at most " +
                  std::to_string(limit) +
                  " (hxdemd --max-queued): wait for some to finish, sweep fewer values, or raise the limit"};
    }
  }

  v1::JobGroup spec;  // what GroupToProto reads back: axes, labels, priority, base hash
  *spec.mutable_axes() = request.axes();
  *spec.mutable_labels() = request.labels();
  spec.set_priority(request.priority());
  spec.set_case_hash(casefile::CaseHash(request.case_()));
  GroupRecord group;
  group.request_id = request.request_id();
  group.owner = caller.name;
  group.spec_json = MessageToStoreJson(spec);
  group.spec_hash = common::Sha256Hex(bytes);
  std::vector<v1::Case> cases;
  std::vector<std::string> values_json;
  for (const casefile::SweepVariant& v : variants) {
    cases.push_back(v.c);
    v1::GroupMember member;
    for (size_t i = 0; i < axes.size(); ++i) {
      v1::SweepValue* value = member.add_values();
      value->set_field(axes[i].field);
      value->set_value(v.values[i]);
    }
    values_json.push_back(MessageToStoreJson(member));
  }
  const std::map<std::string, std::string> labels(request.labels().begin(), request.labels().end());
  bool created = false;
  Result<GroupRecord> record =
      manager_->SubmitGroup(std::move(group), cases, values_json, labels, request.priority(), &created);
  if (!record.ok()) return ToGrpcStatus(record.status());
  if (others(record.value())) return taken;  // lost a race for the request_id
  return GroupToProto(record.value(), response);
}

grpc::ServerUnaryReactor* SimulationsService::GetGroup(grpc::CallbackServerContext* context,
                                                       const v1::GetGroupRequest* request,
                                                       v1::JobGroup* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoGetGroup(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoGetGroup(const Caller& caller, const v1::GetGroupRequest& request,
                                            v1::JobGroup* response) {
  if (request.group_id().empty()) return MissingGroupId("GetGroup");
  Result<GroupRecord> record = VisibleGroup(caller, request.group_id());
  if (!record.ok()) return ToGrpcStatus(record.status());
  return GroupToProto(record.value(), response);
}

grpc::ServerUnaryReactor* SimulationsService::ListGroups(grpc::CallbackServerContext* context,
                                                         const v1::ListGroupsRequest* request,
                                                         v1::ListGroupsResponse* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoListGroups(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoListGroups(const Caller& caller, const v1::ListGroupsRequest& request,
                                              v1::ListGroupsResponse* response) {
  GroupListFilter filter;
  if (!caller.admin) filter.owner = caller.name;
  filter.page_size = request.page_size();
  filter.page_token = request.page_token();
  Result<GroupPage> page = manager_->ListGroups(filter);
  if (!page.ok()) return ToGrpcStatus(page.status());
  for (const GroupRecord& g : page->groups) {
    grpc::Status s = GroupToProto(g, response->add_groups());
    if (!s.ok()) return s;
  }
  response->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* SimulationsService::CancelGroup(grpc::CallbackServerContext* context,
                                                          const v1::CancelGroupRequest* request,
                                                          v1::JobGroup* response) {
  Caller caller;
  grpc::Status who = auth_->Identify(*context, &caller);
  return Reply(context, who.ok() ? DoCancelGroup(caller, *request, response) : who);
}

grpc::Status SimulationsService::DoCancelGroup(const Caller& caller, const v1::CancelGroupRequest& request,
                                               v1::JobGroup* response) {
  if (request.group_id().empty()) return MissingGroupId("CancelGroup");
  Result<GroupRecord> record = VisibleGroup(caller, request.group_id());
  if (!record.ok()) return ToGrpcStatus(record.status());
  // The members that are not running are cancelled first: stopping a running
  // member frees its worker, which would otherwise start a still-queued member
  // of this group before the loop reached it.
  std::vector<const std::string*> running;
  const auto cancel = [this](const std::string& id) -> grpc::Status {
    Result<v1::Job> job = manager_->Cancel(id);  // a finished job comes back unchanged
    if (!job.ok() && job.status().code() != Status::Code::kNotFound) return ToGrpcStatus(job.status());
    return grpc::Status::OK;
  };
  for (const GroupMemberRecord& m : record->members) {
    Result<JobRecord> job = manager_->GetRecord(m.job_id);
    if (job.ok() && job->state == JobState::kRunning) {
      running.push_back(&m.job_id);
      continue;
    }
    if (grpc::Status s = cancel(m.job_id); !s.ok()) return s;
  }
  for (const std::string* id : running) {
    if (grpc::Status s = cancel(*id); !s.ok()) return s;
  }
  return GroupToProto(record.value(), response);
}

}  // namespace hxdem::server
