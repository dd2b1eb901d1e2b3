// Helpers shared by the server tests that talk to a Simulations server over
// gRPC: service_test (an in-process server) and restart_test (hxdemd as a
// child process). The tiny case, unary-call wrappers, polling and a per-test
// temporary directory.
//
// Header-only: inline functions in a named namespace, so several files of
// one test executable may include it.
#pragma once

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "hxdem/case/case_file.h"
#include "hxdem/v1/service.grpc.pb.h"

namespace hxdem::server::test_support {

// The tiny case of the task brief: ~150 particles, runs in seconds.
inline constexpr const char* kTinyCaseJson = R"({
  "name": "tiny",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": true,
                "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}],
  "timeScale": 1500
})";

// kTinyCaseJson parsed; a failed parse or validation is a test failure.
inline v1::Case TinyCase() {
  casefile::CaseOrViolations parsed = casefile::ParseCaseJson(kTinyCaseJson);
  EXPECT_TRUE(parsed.ok()) << casefile::FormatViolations(parsed.error());
  const v1::Case c = parsed.ok() ? std::move(parsed).value() : v1::Case{};
  const std::vector<casefile::Violation> violations = casefile::ValidateCase(c, casefile::Limits{});
  EXPECT_TRUE(violations.empty()) << casefile::FormatViolations(violations);
  return c;
}

inline bool IsFinished(const v1::Job& job) {
  return job.state() == v1::JOB_STATE_SUCCEEDED || job.state() == v1::JOB_STATE_FAILED ||
         job.state() == v1::JOB_STATE_CANCELLED;
}

inline bool IsRunning(const v1::Job& job) { return job.state() == v1::JOB_STATE_RUNNING; }

// TMPDIR/<prefix>_<pid>_<test name>, emptied. The caller removes it.
inline std::filesystem::path FreshTestDir(const std::string& prefix) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    (prefix + "_" + std::to_string(::getpid()) + "_" +
                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::remove_all(dir);
  return dir;
}

// SubmitJob with a 10 s deadline; the new (or, for a known request_id, the
// existing) job in *job.
inline grpc::Status SubmitJob(v1::Simulations::Stub* stub, const v1::Case& c, v1::Job* job,
                              const std::string& request_id = "",
                              const std::map<std::string, std::string>& labels = {}) {
  v1::SubmitJobRequest request;
  *request.mutable_case_() = c;
  request.set_request_id(request_id);
  request.mutable_labels()->insert(labels.begin(), labels.end());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return stub->SubmitJob(&context, request, job);
}

// GetJob with a 5 s deadline.
inline grpc::Status GetJob(v1::Simulations::Stub* stub, const std::string& id, v1::Job* job) {
  v1::GetJobRequest request;
  request.set_job_id(id);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  return stub->GetJob(&context, request, job);
}

inline grpc::Status GetResults(v1::Simulations::Stub* stub, const std::string& id, v1::JobResults* results) {
  v1::GetResultsRequest request;
  request.set_job_id(id);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return stub->GetResults(&context, request, results);
}

// Polls GetJob every 10 ms until `pred(job)` holds (true) or `timeout`
// passes (false); *job is the last Job seen either way.
template <typename Pred>
bool WaitForJob(v1::Simulations::Stub* stub, const std::string& id, Pred pred,
                std::chrono::milliseconds timeout, v1::Job* job) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (GetJob(stub, id, job).ok() && pred(*job)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// Reads a whole DownloadArtifact stream into *bytes; *first is the first
// chunk (size, checksum, filename), *chunks their number. Checks on the way
// that chunks are contiguous and at most 64 KiB.
inline grpc::Status Download(v1::Simulations::Stub* stub, const std::string& id, std::string* bytes,
                             v1::ArtifactChunk* first, int* chunks) {
  v1::DownloadArtifactRequest request;
  request.set_job_id(id);
  grpc::ClientContext context;
  auto reader = stub->DownloadArtifact(&context, request);
  v1::ArtifactChunk chunk;
  *chunks = 0;
  while (reader->Read(&chunk)) {
    if (*chunks == 0) *first = chunk;
    EXPECT_EQ(chunk.offset(), static_cast<int64_t>(bytes->size()));
    EXPECT_LE(chunk.data().size(), 64u * 1024u);
    bytes->append(chunk.data());
    ++*chunks;
  }
  return reader->Finish();
}

// The bytes of a ByteBuffer.
inline std::string Bytes(const grpc::ByteBuffer& buffer) {
  std::vector<grpc::Slice> slices;
  std::string out;
  if (!buffer.Dump(&slices).ok()) return out;
  for (const grpc::Slice& s : slices) out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  return out;
}

// Waits for the next completion-queue event; false on failure or timeout.
inline bool Next(grpc::CompletionQueue* cq) {
  void* tag = nullptr;
  bool ok = false;
  return cq->AsyncNext(&tag, &ok, std::chrono::system_clock::now() + std::chrono::seconds(10)) ==
             grpc::CompletionQueue::NextStatus::GOT_EVENT &&
         ok;
}

// grpc.health.v1.Health/Check for the whole server, spoken with a generic
// stub (Debian ships no health .proto). *response gets the raw reply:
// "\x08\x01" is SERVING.
inline grpc::Status HealthCheck(const std::shared_ptr<grpc::Channel>& channel, std::string* response) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::Status status(grpc::StatusCode::UNKNOWN, "no reply");
  {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    grpc::ByteBuffer request(nullptr, 0);  // HealthCheckRequest{service: ""}
    auto call = stub.PrepareUnaryCall(&context, "/grpc.health.v1.Health/Check", request, &cq);
    call->StartCall();
    grpc::ByteBuffer reply;
    call->Finish(&reply, &status, reinterpret_cast<void*>(1));
    if (!Next(&cq)) status = grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED, "no completion");
    *response = Bytes(reply);
  }
  cq.Shutdown();
  void* tag;
  bool ok;
  while (cq.Next(&tag, &ok)) {
  }
  return status;
}

}  // namespace hxdem::server::test_support
