// How hxdemd's errors reach a gRPC client.
//
// ToGrpcStatus is THE mapping from hxdem::Status (store, runner, engine) to
// grpc::Status: every RPC handler returns errors through it, so a code means
// the same thing on every method. The other helpers build the errors that
// have no hxdem::Status counterpart (an invalid case with its violation list,
// a full queue, a server that is shutting down).
#pragma once

#include <string>
#include <vector>

#include <grpcpp/support/status.h>

#include "hxdem/case/case_file.h"
#include "hxdem/common/status.h"

namespace hxdem::server {

// kInvalidArgument -> INVALID_ARGUMENT, kNotFound -> NOT_FOUND,
// kAlreadyExists -> ALREADY_EXISTS, kFailedPrecondition -> FAILED_PRECONDITION,
// kCancelled -> CANCELLED, kInternal -> INTERNAL; the message is kept as is.
grpc::Status ToGrpcStatus(const hxdem::Status& status);

// INVALID_ARGUMENT for a case with these violations (REQUIRES: not empty).
// The message lists every violation, one per line, after a summary line; the
// binary error details hold a serialized google.rpc.Status whose details[0]
// is a google.rpc.BadRequest with one FieldViolation per violation, in order.
grpc::Status InvalidCaseStatus(const std::vector<casefile::Violation>& violations);

// RESOURCE_EXHAUSTED: `queued` jobs wait and the server accepts at most `limit`.
grpc::Status QueueFullStatus(int64_t queued, int64_t limit);

// UNAVAILABLE: the server is stopping; what the client should do next.
grpc::Status ShuttingDownStatus(const std::string& what);

}  // namespace hxdem::server
