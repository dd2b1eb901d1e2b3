#include "server/service/grpc_status.h"

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace hxdem::server {

grpc::Status ToGrpcStatus(const hxdem::Status& status) {
  using Code = hxdem::Status::Code;
  switch (status.code()) {
    case Code::kOk:
      return grpc::Status::OK;
    case Code::kInvalidArgument:
      return {grpc::StatusCode::INVALID_ARGUMENT, status.message()};
    case Code::kNotFound:
      return {grpc::StatusCode::NOT_FOUND, status.message()};
    case Code::kAlreadyExists:
      return {grpc::StatusCode::ALREADY_EXISTS, status.message()};
    case Code::kFailedPrecondition:
      return {grpc::StatusCode::FAILED_PRECONDITION, status.message()};
    case Code::kCancelled:
      return {grpc::StatusCode::CANCELLED, status.message()};
    case Code::kInternal:
      return {grpc::StatusCode::INTERNAL, status.message()};
  }
  // A code added to hxdem::Status but not here: still an error, never OK.
  return {grpc::StatusCode::UNKNOWN, status.message()};
}

grpc::Status InvalidCaseStatus(const std::vector<casefile::Violation>& violations) {
  std::string message = "the case is invalid (" + std::to_string(violations.size()) +
                        (violations.size() == 1 ? " problem" : " problems") +
                        "); fix these fields and submit again:\n" +
                        casefile::FormatViolations(violations);

  google::rpc::BadRequest bad_request;
  for (const casefile::Violation& v : violations) {
    google::rpc::BadRequest::FieldViolation* fv = bad_request.add_field_violations();
    fv->set_field(v.field);
    fv->set_description(v.description);
  }
  google::rpc::Status rich;
  rich.set_code(static_cast<int32_t>(grpc::StatusCode::INVALID_ARGUMENT));
  rich.set_message(message);
  rich.add_details()->PackFrom(bad_request);
  return {grpc::StatusCode::INVALID_ARGUMENT, message, rich.SerializeAsString()};
}

grpc::Status QueueFullStatus(int64_t queued, int64_t limit) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          std::to_string(queued) + " jobs are queued and this server accepts at most " +
              std::to_string(limit) +
              " (hxdemd --max-queued): wait for some to finish, cancel some, or raise the limit"};
}

grpc::Status ShuttingDownStatus(const std::string& what) {
  return {grpc::StatusCode::UNAVAILABLE,
          "the hxdem server is shutting down: " + what +
              "; queued and running jobs resume when it restarts"};
}

}  // namespace hxdem::server
