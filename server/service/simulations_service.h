// SimulationsService: the hxdem.v1.Simulations gRPC service.
//
// A thin translation layer: it validates requests, converts protos to store
// and manager calls and back, and maps errors through ToGrpcStatus. It runs
// no simulation and holds no job state of its own (that is the JobManager).
// Unary methods answer inline on the callback thread (a store read or write,
// milliseconds), except SubmitJob: it validates inline and is answered by
// the JobManager's committer once the job is written (group commit), so a
// burst of submissions never holds gRPC's few callback threads while the
// disk syncs. The two streams are reactors with one write in flight.
#pragma once

#include "hxdem/v1/service.grpc.pb.h"
#include "server/service/authenticator.h"
#include "server/service/job_manager.h"

namespace hxdem::server {

class SimulationsService final : public v1::Simulations::CallbackService {
 public:
  // REQUIRES: `manager` (and `auth`, if given) outlive the service and the
  // gRPC server using it. Without `auth` every caller is an admin (open mode).
  explicit SimulationsService(JobManager* manager, const Authenticator* auth = nullptr)
      : manager_(manager), auth_(auth != nullptr ? auth : &open_) {}

  grpc::ServerUnaryReactor* SubmitJob(grpc::CallbackServerContext* context,
                                      const v1::SubmitJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* context,
                                   const v1::GetJobRequest* request, v1::Job* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* context,
                                     const v1::ListJobsRequest* request,
                                     v1::ListJobsResponse* response) override;
  grpc::ServerWriteReactor<v1::JobEvent>* WatchJob(grpc::CallbackServerContext* context,
                                                   const v1::WatchJobRequest* request) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* context,
                                      const v1::CancelJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* GetResults(grpc::CallbackServerContext* context,
                                       const v1::GetResultsRequest* request,
                                       v1::JobResults* response) override;
  grpc::ServerWriteReactor<v1::ArtifactChunk>* DownloadArtifact(
      grpc::CallbackServerContext* context, const v1::DownloadArtifactRequest* request) override;
  grpc::ServerUnaryReactor* DeleteJob(grpc::CallbackServerContext* context,
                                      const v1::DeleteJobRequest* request,
                                      v1::DeleteJobResponse* response) override;
  grpc::ServerUnaryReactor* GetServerInfo(grpc::CallbackServerContext* context,
                                          const v1::GetServerInfoRequest* request,
                                          v1::ServerInfo* response) override;
  grpc::ServerUnaryReactor* SubmitSweep(grpc::CallbackServerContext* context,
                                        const v1::SubmitSweepRequest* request,
                                        v1::JobGroup* response) override;
  grpc::ServerUnaryReactor* GetGroup(grpc::CallbackServerContext* context,
                                     const v1::GetGroupRequest* request, v1::JobGroup* response) override;
  grpc::ServerUnaryReactor* ListGroups(grpc::CallbackServerContext* context,
                                       const v1::ListGroupsRequest* request,
                                       v1::ListGroupsResponse* response) override;
  grpc::ServerUnaryReactor* CancelGroup(grpc::CallbackServerContext* context,
                                        const v1::CancelGroupRequest* request,
                                        v1::JobGroup* response) override;

 private:
  // The body of each unary method: fills the response or returns the error.
  // SubmitJob's in two: the checks before the store, and the reply to the
  // store's outcome.
  grpc::Status CheckSubmitJob(const v1::SubmitJobRequest& request);
  grpc::Status SubmitJobReply(const Caller& caller, const v1::SubmitJobRequest& request,
                              Result<NewJobOutcome> outcome, v1::Job* response);
  grpc::Status DoGetJob(const Caller& caller, const v1::GetJobRequest& request, v1::Job* response);
  grpc::Status DoListJobs(const Caller& caller, const v1::ListJobsRequest& request,
                          v1::ListJobsResponse* response);
  grpc::Status DoCancelJob(const Caller& caller, const v1::CancelJobRequest& request,
                           v1::Job* response);
  grpc::Status DoGetResults(const Caller& caller, const v1::GetResultsRequest& request,
                            v1::JobResults* response);
  grpc::Status DoDeleteJob(const Caller& caller, const v1::DeleteJobRequest& request,
                           v1::DeleteJobResponse* response);
  grpc::Status DoGetServerInfo(const Caller& caller, v1::ServerInfo* response);
  grpc::Status DoSubmitSweep(const Caller& caller, const v1::SubmitSweepRequest& request,
                             v1::JobGroup* response);
  grpc::Status DoGetGroup(const Caller& caller, const v1::GetGroupRequest& request, v1::JobGroup* response);
  grpc::Status DoListGroups(const Caller& caller, const v1::ListGroupsRequest& request,
                            v1::ListGroupsResponse* response);
  grpc::Status DoCancelGroup(const Caller& caller, const v1::CancelGroupRequest& request,
                             v1::JobGroup* response);
  // The record of group `id` if `caller` may see it; kNotFound otherwise.
  Result<GroupRecord> VisibleGroup(const Caller& caller, const std::string& id);
  // The JobGroup message of a stored group, with every member job as it is now.
  grpc::Status GroupToProto(const GroupRecord& record, v1::JobGroup* out);
  // The record of job `id` if `caller` may see it; kNotFound otherwise.
  Result<JobRecord> VisibleJob(const Caller& caller, const std::string& id);
  // The record of a SUCCEEDED job, or FAILED_PRECONDITION naming its state
  // and what `what` (e.g. "results") needs.
  Result<JobRecord> SucceededJob(const Caller& caller, const std::string& id,
                                 const std::string& what);

  JobManager* const manager_;
  const Authenticator open_;  // the open-mode authenticator used when none is given
  const Authenticator* const auth_;
};

}  // namespace hxdem::server
