// Session: the client's connection to one hxdemd, and the one place where
// gRPC outcomes become CliErrors (exit code + message).
//
// Every call made through a Session is fail-fast (wait_for_ready false): when
// nothing listens at the address the call fails within the connect deadline
// instead of waiting for a server to appear. Unary calls also carry a
// deadline (default 10 s); streams carry none (a watch may last hours) but
// still fail fast on connect.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "client/cli_error.h"
#include "hxdem/v1/service.grpc.pb.h"

namespace hxdem::cli {

// What the failed call was doing; changes how some codes are read.
enum class RpcKind {
  kSubmit,  // INVALID_ARGUMENT means an invalid case (exit 2)
  kOther,   // INVALID_ARGUMENT without BadRequest details is a usage error (exit 1)
};

// How to reach the server: TLS and the bearer token.
struct SessionOptions {
  bool tls = false;    // gRPC SSL credentials, trusting ca_pem
  std::string ca_pem;  // PEM of the CA that signed the server's certificate
  std::string token;   // sent as "authorization: Bearer TOKEN"; "" = none
  std::chrono::milliseconds unary_deadline = std::chrono::seconds(10);
};

class Session {
 public:
  // Does not connect yet (gRPC connects on the first call).
  // REQUIRES: `address` passed CheckServerAddress.
  explicit Session(std::string address, SessionOptions options = {});

  const std::string& address() const { return address_; }
  hxdem::v1::Simulations::Stub& stub() { return *stub_; }

  // Prepares `ctx` for a unary call: deadline, fail fast, the token.
  void PrepareUnary(grpc::ClientContext* ctx) const;
  // Prepares `ctx` for a server stream: fail fast, no overall deadline.
  void PrepareStream(grpc::ClientContext* ctx) const;

  // One unary call on a fresh context prepared by PrepareUnary, e.g.
  //   session.Unary(&hxdem::v1::Simulations::Stub::GetJob, request, &job);
  // Each call needs its own context (gRPC forbids reuse), hence one here.
  template <typename Request, typename Response>
  grpc::Status Unary(grpc::Status (hxdem::v1::Simulations::Stub::*rpc)(grpc::ClientContext*, const Request&,
                                                                        Response*),
                     const Request& request, Response* response) {
    grpc::ClientContext ctx;
    PrepareUnary(&ctx);
    return (stub_.get()->*rpc)(&ctx, request, response);
  }

  // The error for a failed call. `action` names what was attempted, e.g.
  // "submit the case", for the message.
  CliError ErrorFrom(const grpc::Status& status, RpcKind kind, const std::string& action) const;

 private:
  void AddToken(grpc::ClientContext* ctx) const;

  std::string address_;
  SessionOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<hxdem::v1::Simulations::Stub> stub_;
};

// Pure mapping behind Session::ErrorFrom (unit-tested without a server):
//   UNAVAILABLE, DEADLINE_EXCEEDED -> kUnreachable, naming the address and how to fix it
//   UNAUTHENTICATED -> kUsage with the server's hint (--token / HXDEM_TOKEN)
//   NOT_FOUND -> kNotFound; INVALID_ARGUMENT -> kInvalidCase (every BadRequest
//   violation, one per line) or kUsage (see RpcKind); anything else -> kServerError.
CliError MapRpcError(const grpc::Status& status, RpcKind kind, const std::string& action,
                     const std::string& address);

// The BadRequest field violations in a status's binary details, one
// "field: description" per line; empty when there are none.
std::string FormatBadRequest(const grpc::Status& status);

// A short reason for a connection failure taken from gRPC's message, e.g.
// "connection refused"; "" when the message gives none.
std::string ConnectFailureReason(const std::string& grpc_message);

}  // namespace hxdem::cli
