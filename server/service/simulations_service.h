// SimulationsService: the hxdem.v1.Simulations gRPC service.
//
// A thin translation layer: it validates requests, converts protos to store
// and manager calls and back, and maps errors through ToGrpcStatus. It runs
// no simulation and holds no job state of its own (that is the JobManager).
// Unary methods answer inline on the callback thread (a store read or write,
// milliseconds); the two streams are reactors with one write in flight.
#pragma once

#include "hxdem/v1/service.grpc.pb.h"
#include "server/service/job_manager.h"

namespace hxdem::server {

class SimulationsService final : public v1::Simulations::CallbackService {
 public:
  // REQUIRES: `manager` outlives the service and the gRPC server using it.
  explicit SimulationsService(JobManager* manager) : manager_(manager) {}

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

 private:
  // The body of each unary method: fills the response or returns the error.
  grpc::Status DoSubmitJob(const v1::SubmitJobRequest& request, v1::Job* response);
  grpc::Status DoListJobs(const v1::ListJobsRequest& request, v1::ListJobsResponse* response);
  grpc::Status DoGetResults(const v1::GetResultsRequest& request, v1::JobResults* response);
  // The record of a SUCCEEDED job, or FAILED_PRECONDITION naming its state
  // and what `what` (e.g. "results") needs.
  Result<JobRecord> SucceededJob(const std::string& id, const std::string& what);

  JobManager* const manager_;
};

}  // namespace hxdem::server
