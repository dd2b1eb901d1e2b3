#include "client/grpc_session.h"

#include <algorithm>
#include <cctype>
#include <utility>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace hxdem::cli {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "code " + std::to_string(static_cast<int>(code));
  }
}

std::string UnreachableHint() { return "start it with `hxdemd` or set --server/HXDEM_SERVER"; }

}  // namespace

std::string ConnectFailureReason(const std::string& grpc_message) {
  const std::string m = Lower(grpc_message);
  if (m.find("connection refused") != std::string::npos) return "connection refused";
  if (m.find("dns") != std::string::npos || m.find("resolve") != std::string::npos) {
    return "host name not resolved";
  }
  if (m.find("timed out") != std::string::npos || m.find("timeout") != std::string::npos) {
    return "connection timed out";
  }
  if (m.find("no route") != std::string::npos) return "no route to host";
  if (m.find("failed to connect") != std::string::npos || m.find("connection reset") != std::string::npos ||
      m.find("socket closed") != std::string::npos) {
    return "connection failed";
  }
  return "";
}

std::string FormatBadRequest(const grpc::Status& status) {
  if (status.error_details().empty()) return "";
  google::rpc::Status rich;
  if (!rich.ParseFromString(status.error_details())) return "";
  std::string lines;
  for (const google::protobuf::Any& any : rich.details()) {
    google::rpc::BadRequest bad;
    if (!any.Is<google::rpc::BadRequest>() || !any.UnpackTo(&bad)) continue;
    for (const auto& v : bad.field_violations()) {
      if (!lines.empty()) lines += '\n';
      lines += v.field().empty() ? v.description() : v.field() + ": " + v.description();
    }
  }
  return lines;
}

CliError MapRpcError(const grpc::Status& status, RpcKind kind, const std::string& action,
                     const std::string& address) {
  const std::string& msg = status.error_message();
  switch (status.error_code()) {
    case grpc::StatusCode::UNAVAILABLE: {
      const std::string reason = ConnectFailureReason(msg);
      if (!reason.empty() || msg.empty()) {
        return {ExitCode::kUnreachable, "cannot reach hxdem server at " + address + " (" +
                                            (reason.empty() ? "unavailable" : reason) +
                                            "): " + UnreachableHint()};
      }
      // The server answered but refuses work (e.g. it is shutting down).
      return {ExitCode::kUnreachable,
              "hxdem server at " + address + " is unavailable: " + msg + " (try again shortly)"};
    }
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return {ExitCode::kUnreachable, "hxdem server at " + address + " did not answer in time while trying to " +
                                          action + ": check that `hxdemd` runs there, or set --server/HXDEM_SERVER"};
    case grpc::StatusCode::UNAUTHENTICATED:
      return {ExitCode::kUsage, "hxdem server at " + address + " refused the call: " + msg};
    case grpc::StatusCode::NOT_FOUND:
      return {ExitCode::kNotFound, msg.empty() ? "not found" : msg};
    case grpc::StatusCode::INVALID_ARGUMENT: {
      const std::string violations = FormatBadRequest(status);
      if (!violations.empty()) {
        return {ExitCode::kInvalidCase, "the server rejected the case:\n" + violations};
      }
      if (kind == RpcKind::kSubmit) return {ExitCode::kInvalidCase, "the server rejected the case: " + msg};
      return {ExitCode::kUsage, "the server rejected the request: " + msg};
    }
    default:
      return {ExitCode::kServerError,
              "could not " + action + ": server error " + CodeName(status.error_code()) + ": " + msg};
  }
}

Session::Session(std::string address, SessionOptions options)
    : address_(std::move(address)), options_(std::move(options)) {
  grpc::ChannelArguments args;
  // Short reconnect backoff: submit retries UNAVAILABLE a few times within
  // seconds, and each retry should really try to connect again rather than
  // fail at once while the channel sits out a long backoff.
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, 200);
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, 1000);
  // Results of a large run can exceed the 4 MiB default.
  args.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (options_.tls) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = options_.ca_pem;
    credentials = grpc::SslCredentials(ssl);
  }
  channel_ = grpc::CreateCustomChannel(address_, credentials, args);
  stub_ = hxdem::v1::Simulations::NewStub(channel_);
}

void Session::AddToken(grpc::ClientContext* ctx) const {
  // Plain metadata rather than call credentials: gRPC refuses call
  // credentials on a plain-text channel, and a loopback server with tokens
  // but no TLS is a valid set-up.
  if (!options_.token.empty()) ctx->AddMetadata("authorization", "Bearer " + options_.token);
}

void Session::PrepareUnary(grpc::ClientContext* ctx) const {
  ctx->set_wait_for_ready(false);
  ctx->set_deadline(std::chrono::system_clock::now() + options_.unary_deadline);
  AddToken(ctx);
}

void Session::PrepareStream(grpc::ClientContext* ctx) const {
  ctx->set_wait_for_ready(false);
  AddToken(ctx);
}

CliError Session::ErrorFrom(const grpc::Status& status, RpcKind kind, const std::string& action) const {
  return MapRpcError(status, kind, action, address_);
}

}  // namespace hxdem::cli
