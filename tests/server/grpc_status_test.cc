// server/service/grpc_status: the one mapping from hxdem::Status to
// grpc::Status, and the errors that have no hxdem::Status counterpart.
#include "server/service/grpc_status.h"

#include <gtest/gtest.h>

#include <string>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace hxdem::server {
namespace {

TEST(GrpcStatusTest, EveryStoreCodeMapsToItsGrpcCode) {
  EXPECT_TRUE(ToGrpcStatus(Status::Ok()).ok());
  EXPECT_EQ(ToGrpcStatus(Status::InvalidArgument("x")).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(ToGrpcStatus(Status::NotFound("x")).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ToGrpcStatus(Status::AlreadyExists("x")).error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(ToGrpcStatus(Status::FailedPrecondition("x")).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(ToGrpcStatus(Status::Cancelled("x")).error_code(), grpc::StatusCode::CANCELLED);
  grpc::Status internal = ToGrpcStatus(Status::Internal("disk full at /var/x"));
  EXPECT_EQ(internal.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_EQ(internal.error_message(), "disk full at /var/x");
}

TEST(GrpcStatusTest, InvalidCaseCarriesEveryViolationAsBadRequest) {
  const grpc::Status s =
      InvalidCaseStatus({{"exchanger.width", "must be > 0"}, {"timeScale", "must be >= 1"}});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("2 problems"), std::string::npos) << s.error_message();
  google::rpc::Status rich;
  ASSERT_TRUE(rich.ParseFromString(s.error_details()));
  ASSERT_EQ(rich.details_size(), 1);
  google::rpc::BadRequest bad_request;
  ASSERT_TRUE(rich.details(0).UnpackTo(&bad_request));
  ASSERT_EQ(bad_request.field_violations_size(), 2);
  EXPECT_EQ(bad_request.field_violations(0).field(), "exchanger.width");
  EXPECT_EQ(bad_request.field_violations(1).description(), "must be >= 1");
}

TEST(GrpcStatusTest, QueueFullNamesTheLimitAndTheFlag) {
  const grpc::Status s = QueueFullStatus(7, 7);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(s.error_message().find("--max-queued"), std::string::npos) << s.error_message();
  EXPECT_EQ(ShuttingDownStatus("retry").error_code(), grpc::StatusCode::UNAVAILABLE);
}

}  // namespace
}  // namespace hxdem::server
