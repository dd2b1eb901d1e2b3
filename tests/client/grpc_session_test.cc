#include "client/grpc_session.h"

#include <string>

#include <gtest/gtest.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace hxdem::cli {
namespace {

constexpr char kAddr[] = "127.0.0.1:50051";

// A status shaped like hxdemd's invalid-case reply: BadRequest in the details.
grpc::Status InvalidCase() {
  google::rpc::BadRequest bad;
  auto* a = bad.add_field_violations();
  a->set_field("tubes[3].x");
  a->set_description("outside the exchanger; set 0 < x < width");
  auto* b = bad.add_field_violations();
  b->set_field("");
  b->set_description("the case has no tubes");
  google::rpc::Status rich;
  rich.set_code(3);
  rich.set_message("invalid case");
  rich.add_details()->PackFrom(bad);
  return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "invalid case", rich.SerializeAsString());
}

TEST(MapRpcErrorTest, ConnectionRefusedNamesAddressAndFix) {
  const grpc::Status s(grpc::StatusCode::UNAVAILABLE,
                       "failed to connect to all addresses; last error: UNKNOWN: ipv4:127.0.0.1:50051: Failed to "
                       "connect to remote host: Connection refused");
  const CliError e = MapRpcError(s, RpcKind::kOther, "list jobs", kAddr);
  EXPECT_EQ(e.code, ExitCode::kUnreachable);
  EXPECT_EQ(e.message,
            "cannot reach hxdem server at 127.0.0.1:50051 (connection refused): start it with `hxdemd` or set "
            "--server/HXDEM_SERVER");
}

TEST(MapRpcErrorTest, ShuttingDownServerIsUnavailableWithItsMessage) {
  const grpc::Status s(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
  const CliError e = MapRpcError(s, RpcKind::kSubmit, "submit", kAddr);
  EXPECT_EQ(e.code, ExitCode::kUnreachable);
  EXPECT_NE(e.message.find("shutting down"), std::string::npos);
}

TEST(MapRpcErrorTest, DeadlineIsUnreachable) {
  const CliError e =
      MapRpcError(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "Deadline Exceeded"), RpcKind::kOther,
                  "look up job j-1", kAddr);
  EXPECT_EQ(e.code, ExitCode::kUnreachable);
  EXPECT_NE(e.message.find("look up job j-1"), std::string::npos);
}

TEST(MapRpcErrorTest, NotFound) {
  const CliError e = MapRpcError(grpc::Status(grpc::StatusCode::NOT_FOUND, "no job j-0000"), RpcKind::kOther,
                                 "look up job", kAddr);
  EXPECT_EQ(e.code, ExitCode::kNotFound);
  EXPECT_EQ(e.message, "no job j-0000");
}

TEST(MapRpcErrorTest, InvalidCaseListsEveryViolation) {
  const CliError e = MapRpcError(InvalidCase(), RpcKind::kSubmit, "submit", kAddr);
  EXPECT_EQ(e.code, ExitCode::kInvalidCase);
  EXPECT_EQ(e.message,
            "the server rejected the case:\n"
            "tubes[3].x: outside the exchanger; set 0 < x < width\n"
            "the case has no tubes");
}

TEST(MapRpcErrorTest, InvalidArgumentWithoutDetails) {
  const grpc::Status s(grpc::StatusCode::INVALID_ARGUMENT, "bad page token");
  EXPECT_EQ(MapRpcError(s, RpcKind::kOther, "list jobs", kAddr).code, ExitCode::kUsage);
  EXPECT_EQ(MapRpcError(s, RpcKind::kSubmit, "submit", kAddr).code, ExitCode::kInvalidCase);
}

TEST(MapRpcErrorTest, OtherCodesAreServerErrors) {
  const CliError e = MapRpcError(grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "queue full"),
                                 RpcKind::kSubmit, "submit c.json", kAddr);
  EXPECT_EQ(e.code, ExitCode::kServerError);
  EXPECT_EQ(e.message, "could not submit c.json: server error RESOURCE_EXHAUSTED: queue full");
}

TEST(FormatBadRequestTest, GarbageDetailsAreIgnored) {
  EXPECT_EQ(FormatBadRequest(grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "x", "\xff\xff not a proto")), "");
  EXPECT_EQ(FormatBadRequest(grpc::Status::OK), "");
}

TEST(ConnectFailureReasonTest, Reasons) {
  EXPECT_EQ(ConnectFailureReason("... Connection refused"), "connection refused");
  EXPECT_EQ(ConnectFailureReason("DNS resolution failed for nohost:1"), "host name not resolved");
  EXPECT_EQ(ConnectFailureReason("Server is shutting down"), "");
}

}  // namespace
}  // namespace hxdem::cli
