// The Simulations service end to end: a real gRPC server on a loopback port
// (port 0) and a real client stub; submitting, idempotency and the queue limit,
// cancelling, validation errors, listing and shutdown.
//
// Most tests inject a FakeRunner (service_fixture.h: a scripted "simulation"
// that reports progress, honours the stop flag and writes a result file), so
// they exercise the queue and the error mapping in milliseconds and without
// the engine. Streams (WatchJob, DownloadArtifact) and the real-engine test
// are in service_stream_test.cc; the units behind the service have their own
// files: grpc_status_test.cc, daemon_flags_test.cc, file_digest_test.cc
// (SHA-256 itself is tested with common/, in tests/client/sha256_test.cc).
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "hxdem/case/case_file.h"
#include "tests/server/service_fixture.h"

namespace hxdem::server::service_test {
namespace {

TEST_F(ServiceTest, SubmitWatchResults) {
  // Longer than the 250 ms progress throttle: the first report goes out when
  // the job starts, possibly before the watcher subscribes, so a shorter job
  // could end with no progress event at all (this test was flaky at 150 ms).
  fake_.duration = 600ms;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  EXPECT_EQ(job.id().rfind("j-", 0), 0u);
  EXPECT_EQ(job.state(), v1::JOB_STATE_QUEUED);
  EXPECT_EQ(job.case_().exchanger().width(), 0.3);  // the case comes back

  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(Watch(job.id(), &events).ok());
  ASSERT_GE(events.size(), 3u);  // current Job, progress..., terminal Job
  EXPECT_TRUE(events.front().has_job());
  EXPECT_EQ(events.front().job().id(), job.id());
  ASSERT_TRUE(events.back().has_job());
  EXPECT_EQ(events.back().job().state(), v1::JOB_STATE_SUCCEEDED);
  int progress_events = 0;
  for (const v1::JobEvent& e : events) {
    if (e.has_progress()) {
      ++progress_events;
      EXPECT_EQ(e.progress().phase(), v1::PHASE_DISCHARGING);
      EXPECT_EQ(e.progress().time_scale(), 2000.0);
    }
  }
  // 600 ms of reports every 20 ms, throttled to one per 250 ms: at t ~ 0
  // (if the watcher was already subscribed), ~250 and ~500 ms.
  EXPECT_GE(progress_events, 1);
  EXPECT_LE(progress_events, 3);

  v1::JobResults results;
  ASSERT_TRUE(test_support::GetResults(stub_.get(), job.id(), &results).ok());
  EXPECT_EQ(results.job_id(), job.id());
  ASSERT_EQ(results.tracers_size(), 5);
  EXPECT_EQ(results.tracers(3).id(), 103);
  EXPECT_EQ(results.tracers(3).time(), 13.0);
  EXPECT_EQ(results.stats().particles(), 150);
  EXPECT_EQ(results.stats().case_hash(), job.case_hash());
  EXPECT_EQ(results.regions(0).name(), "MFRC");
  EXPECT_EQ(results.voidages(0).samples(), 12);
  EXPECT_EQ(results.mass_balance_size(), 1);
  EXPECT_EQ(results.artifact().size(), 150 * 1024);
}

TEST_F(ServiceTest, RetryWithSameRequestIdReturnsSameJobAndRunsOnce) {
  v1::Job first, second;
  ASSERT_TRUE(Submit(TinyCase(), &first, "req-42").ok());
  ASSERT_TRUE(Submit(TinyCase(), &second, "req-42").ok());
  EXPECT_EQ(first.id(), second.id());
  ASSERT_TRUE(WaitFor(first.id(), IsFinished, 5s, &first));
  v1::Job third;
  ASSERT_TRUE(Submit(TinyCase(), &third, "req-42").ok());
  EXPECT_EQ(third.id(), first.id());
  EXPECT_EQ(third.state(), v1::JOB_STATE_SUCCEEDED);
  std::this_thread::sleep_for(300ms);  // give a wrongly queued duplicate time to start
  EXPECT_EQ(fake_.runs().size(), 1u);

  // The same request_id with a different case is refused.
  v1::Case other = TinyCase();
  other.mutable_exchanger()->set_width(0.32);
  v1::Job rejected;
  EXPECT_EQ(Submit(other, &rejected, "req-42").error_code(), grpc::StatusCode::ALREADY_EXISTS);
}

// A server whose single worker is held busy and whose queue takes one job.
class FullQueueServiceTest : public ServiceFixture {
 protected:
  void SetUp() override {
    fake_.hold_at_gate = true;
    StartServer(fake_.AsRunner(), /*max_queued=*/1);
  }
  FakeRunner fake_;
};

// Regression: --max-queued was checked before the request_id lookup, so
// retrying an accepted request while the queue was full returned
// RESOURCE_EXHAUSTED instead of the job it had already created.
TEST_F(FullQueueServiceTest, RetryOfAnAcceptedRequestGetsItsJobWhileTheQueueIsFull) {
  v1::Job running, queued;
  ASSERT_TRUE(Submit(TinyCase(), &running, "req-running").ok());
  ASSERT_TRUE(WaitFor(running.id(), IsRunning, 5s, &running));
  ASSERT_TRUE(fake_.WaitForRuns(1, 5s));  // its worker is in the runner, held at the gate
  ASSERT_TRUE(Submit(TinyCase(), &queued, "req-queued").ok());  // the queue is now full

  v1::Job refused;
  const grpc::Status full = Submit(TinyCase(), &refused, "req-new");
  EXPECT_EQ(full.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << full.error_message();

  v1::Job retry;
  grpc::Status s = Submit(TinyCase(), &retry, "req-queued");
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(retry.id(), queued.id());
  EXPECT_EQ(retry.state(), v1::JOB_STATE_QUEUED);
  s = Submit(TinyCase(), &retry, "req-running");
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(retry.id(), running.id());

  // Reusing a request_id for another case is still refused as a conflict.
  v1::Case other = TinyCase();
  other.mutable_exchanger()->set_width(0.32);
  EXPECT_EQ(Submit(other, &retry, "req-queued").error_code(), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(fake_.runs().size(), 1u);
}

TEST_F(ServiceTest, CancelledQueuedJobNeverStarts) {
  fake_.hold_at_gate = true;  // the single worker is busy with the first job
  v1::Job busy, queued;
  ASSERT_TRUE(Submit(TinyCase(), &busy).ok());
  ASSERT_TRUE(WaitFor(busy.id(), IsRunning, 5s, &busy));
  ASSERT_TRUE(Submit(TinyCase(), &queued).ok());

  v1::CancelJobRequest request;
  request.set_job_id(queued.id());
  v1::Job cancelled;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, request, &cancelled).ok());
  EXPECT_EQ(cancelled.state(), v1::JOB_STATE_CANCELLED);

  fake_.OpenGate();
  ASSERT_TRUE(WaitFor(busy.id(), IsFinished, 5s, &busy));
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(fake_.runs().size(), 1u);
  EXPECT_NE(fake_.runs()[0].find(busy.id()), std::string::npos);
  v1::Job after;
  ASSERT_TRUE(Get(queued.id(), &after).ok());
  EXPECT_EQ(after.state(), v1::JOB_STATE_CANCELLED);
  EXPECT_EQ(after.started_unix_ms(), 0);
}

TEST_F(ServiceTest, CancelledRunningJobStopsWithinOneSecond) {
  fake_.duration = 60s;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsRunning, 5s, &job));

  // A watcher sees the cancellation as the stream's terminal Job.
  std::vector<v1::JobEvent> events;
  grpc::Status watch_status;
  std::thread watcher([&] { watch_status = Watch(job.id(), &events); });

  const auto start = Clock::now();
  v1::CancelJobRequest request;
  request.set_job_id(job.id());
  v1::Job reply;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->CancelJob(&context, request, &reply).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  EXPECT_LT(Clock::now() - start, 1s);
  EXPECT_EQ(job.state(), v1::JOB_STATE_CANCELLED);

  watcher.join();
  EXPECT_TRUE(watch_status.ok()) << watch_status.error_message();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().job().state(), v1::JOB_STATE_CANCELLED);

  v1::JobResults results;
  grpc::Status s = test_support::GetResults(stub_.get(), job.id(), &results);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(s.error_message().find("CANCELLED"), std::string::npos) << s.error_message();
}

TEST_F(ServiceTest, InvalidCaseListsEveryViolationInBadRequest) {
  v1::Case bad = TinyCase();
  bad.mutable_exchanger()->set_width(-1.0);
  bad.set_time_scale(0.5);
  bad.mutable_tubes(0)->set_diameter(-0.06);
  const std::vector<casefile::Violation> expected = casefile::ValidateCase(bad, casefile::Limits{});
  ASSERT_GE(expected.size(), 3u);

  v1::Job job;
  grpc::Status s = Submit(bad, &job);
  ASSERT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  google::rpc::Status rich;
  ASSERT_TRUE(rich.ParseFromString(s.error_details()));
  EXPECT_EQ(rich.code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  ASSERT_EQ(rich.details_size(), 1);
  google::rpc::BadRequest bad_request;
  ASSERT_TRUE(rich.details(0).UnpackTo(&bad_request));
  ASSERT_EQ(bad_request.field_violations_size(), static_cast<int>(expected.size()));
  std::set<std::string> fields;
  for (int i = 0; i < bad_request.field_violations_size(); ++i) {
    EXPECT_EQ(bad_request.field_violations(i).field(), expected[i].field);
    EXPECT_EQ(bad_request.field_violations(i).description(), expected[i].description);
    EXPECT_NE(s.error_message().find(expected[i].description), std::string::npos);
    fields.insert(expected[i].field);
  }
  EXPECT_TRUE(fields.count("timeScale") || fields.count("time_scale"))
      << casefile::FormatViolations(expected);

  // Nothing was stored.
  v1::ListJobsRequest list_request;
  v1::ListJobsResponse list;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->ListJobs(&context, list_request, &list).ok());
  EXPECT_EQ(list.jobs_size(), 0);
}

TEST_F(ServiceTest, UnknownIdIsNotFoundNamingTheId) {
  const std::string id = "j-00000000deadbeef";
  v1::Job job;
  grpc::Status s = Get(id, &job);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(s.error_message().find(id), std::string::npos) << s.error_message();

  std::vector<v1::JobEvent> events;
  s = Watch(id, &events);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(events.empty());

  {
    v1::CancelJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    EXPECT_EQ(stub_->CancelJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::GetResultsRequest request;
    request.set_job_id(id);
    v1::JobResults results;
    grpc::ClientContext context;
    EXPECT_EQ(stub_->GetResults(&context, request, &results).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::DownloadArtifactRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    auto reader = stub_->DownloadArtifact(&context, request);
    v1::ArtifactChunk chunk;
    EXPECT_FALSE(reader->Read(&chunk));
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    v1::Job empty;
    grpc::Status missing = Get("", &empty);
    EXPECT_EQ(missing.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_NE(missing.error_message().find("job_id"), std::string::npos);
  }
}

TEST_F(ServiceTest, ListFiltersByStateAndLabelAndPagesNewestFirst) {
  std::vector<std::string> ids;  // submission order
  for (int i = 0; i < 7; ++i) {
    v1::Job job;
    ASSERT_TRUE(Submit(TinyCase(), &job, "", {{"sweep", i % 2 == 0 ? "even" : "odd"}}).ok());
    ids.push_back(job.id());
    std::this_thread::sleep_for(2ms);  // distinct creation times
  }
  // Even jobs: 0, 2, 4, 6 -> newest first 6, 4, 2, 0; pages of 3 then 1.
  std::vector<std::string> seen;
  std::string token;
  std::vector<int> page_sizes;
  do {
    v1::ListJobsRequest request;
    (*request.mutable_labels())["sweep"] = "even";
    request.set_page_size(3);
    request.set_page_token(token);
    v1::ListJobsResponse response;
    grpc::ClientContext context;
    ASSERT_TRUE(stub_->ListJobs(&context, request, &response).ok());
    page_sizes.push_back(response.jobs_size());
    for (const v1::Job& j : response.jobs()) seen.push_back(j.id());
    token = response.next_page_token();
  } while (!token.empty() && page_sizes.size() < 10);
  EXPECT_EQ(page_sizes, (std::vector<int>{3, 1}));
  EXPECT_EQ(seen, (std::vector<std::string>{ids[6], ids[4], ids[2], ids[0]}));

  // After all have run: a state filter.
  v1::Job last;
  ASSERT_TRUE(WaitFor(ids.back(), IsFinished, 10s, &last));
  v1::ListJobsRequest request;
  request.set_state(v1::JOB_STATE_SUCCEEDED);
  v1::ListJobsResponse response;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->ListJobs(&context, request, &response).ok());
  EXPECT_EQ(response.jobs_size(), 7);
  request.set_state(v1::JOB_STATE_QUEUED);
  v1::ListJobsResponse none;
  grpc::ClientContext context2;
  ASSERT_TRUE(stub_->ListJobs(&context2, request, &none).ok());
  EXPECT_EQ(none.jobs_size(), 0);

  // A made-up page token is refused.
  v1::ListJobsRequest bad;
  bad.set_page_token("not-a-token");
  grpc::ClientContext context3;
  EXPECT_EQ(stub_->ListJobs(&context3, bad, &none).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ServiceTest, ResultsOfAnUnfinishedJobAreAFailedPrecondition) {
  fake_.duration = 60s;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  v1::JobResults results;
  grpc::Status s = test_support::GetResults(stub_.get(), job.id(), &results);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(s.error_message().find("QUEUED") != std::string::npos ||
              s.error_message().find("RUNNING") != std::string::npos)
      << s.error_message();
}

TEST_F(ServiceTest, ShutdownPutsTheRunningJobBackInTheQueue) {
  fake_.duration = 60s;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsRunning, 5s, &job));
  const auto start = Clock::now();
  manager_->Shutdown();
  EXPECT_LT(Clock::now() - start, 1s);
  Result<JobRecord> record = manager_->GetRecord(job.id());
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->state, JobState::kQueued);
  EXPECT_TRUE(record->error.empty());
}

TEST_F(ServiceFixture, FailedRunIsFailedWithTheEngineMessage) {
  StartServer([](const v1::Case&, const std::string&, const ProgressCallback&,
                 const std::atomic<bool>*, const JobCheckpoints&) -> Result<JobRunOutput> {
    return Status::FailedPrecondition("the bed did not settle within settle.maxTime = 10 s");
  });
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(Watch(job.id(), &events).ok());
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.back().job().state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(events.back().job().error().find("did not settle"), std::string::npos);
}

}  // namespace
}  // namespace hxdem::server::service_test
