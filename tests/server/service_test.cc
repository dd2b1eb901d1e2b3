// The Simulations service end to end: a real gRPC server on a loopback port
// (port 0) and a real client stub.
//
// Most tests inject a FakeRunner (a scripted "simulation" that reports
// progress, honours the stop flag and writes a result file), so they exercise
// the queue, the streams and the error mapping in milliseconds and without
// the engine. The EngineService tests at the end run the real engine on a
// tiny case (built only when the runner library is part of the build).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "hxdem/case/case_file.h"
#include "hxdem/v1/service.grpc.pb.h"
#include "server/service/daemon_flags.h"
#include "server/service/grpc_status.h"
#include "server/service/job_manager.h"
#include "server/service/sha256.h"
#include "server/service/simulations_service.h"
#include "server/store/job_store.h"
#ifdef HXDEM_HAVE_ENGINE_RUNNER
#include "server/service/engine_job_runner.h"
#endif

namespace hxdem::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// The tiny case of the task brief: ~150 particles, runs in seconds.
constexpr const char* kTinyCaseJson = R"({
  "name": "tiny",
  "particles": {"diameter": 0.04},
  "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": true,
                "fillHeight": 0.45},
  "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}],
  "timeScale": 2000
})";

v1::Case TinyCase() {
  v1::Case c;
  std::vector<casefile::Violation> errors;
  EXPECT_TRUE(casefile::ParseCaseJson(kTinyCaseJson, &c, &errors))
      << casefile::FormatViolations(errors);
  EXPECT_TRUE(casefile::ValidateCase(c, casefile::Limits{}).empty())
      << casefile::FormatViolations(casefile::ValidateCase(c, casefile::Limits{}));
  return c;
}

// ---------------------------------------------------------------- fake runner

// A scripted job: reports progress every 20 ms for `duration` (or until the
// stop flag), optionally waits at a gate first, then writes a 150 KiB result
// file (three download chunks) and returns five tracers.
class FakeRunner {
 public:
  std::chrono::milliseconds duration{150};
  std::atomic<bool> hold_at_gate{false};

  JobRunner AsRunner() {
    return [this](const v1::Case&, const std::string& out_dir, const ProgressObserver& observer,
                  const std::atomic<bool>* stop) { return Run(out_dir, observer, stop); };
  }
  void OpenGate() {
    std::lock_guard<std::mutex> lock(mu_);
    hold_at_gate = false;
    gate_cv_.notify_all();
  }
  // Job directories of every run started, in order.
  std::vector<std::string> runs() {
    std::lock_guard<std::mutex> lock(mu_);
    return runs_;
  }

 private:
  Result<JobRunOutput> Run(const std::string& out_dir, const ProgressObserver& observer,
                           const std::atomic<bool>* stop) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      runs_.push_back(out_dir);
      // Polled as well as notified: the stop flag is raised without our cv.
      while (hold_at_gate && !stop->load()) gate_cv_.wait_for(lock, 10ms);
    }
    const auto start = Clock::now();
    Progress p;
    p.phase = Phase::kDischarging;
    p.tracers_total = 5;
    while (Clock::now() - start < duration) {
      if (stop->load()) return Status::Cancelled("stopped");
      p.step += 100;
      p.fraction = std::min(1.0, (Clock::now() - start) / std::chrono::duration<double>(duration));
      observer(p);
      std::this_thread::sleep_for(20ms);
    }
    std::filesystem::create_directories(out_dir);
    const std::string path = out_dir + "/results.h5";
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 150 * 1024; ++i) out.put(static_cast<char>((i * 7 + i / 1000) & 0xff));
    out.close();
    JobRunOutput output;
    output.artifact_path = path;
    output.result.tracers_total = 5;
    output.result.tracers_out = 5;
    output.result.stats.particles = 150;
    output.result.stats.time_scale = 2000;
    for (int i = 0; i < 5; ++i) {
      output.result.tracers.push_back({100 + i, 0.05 * i, 10.0 + i, (10.0 + i) / 12.0});
    }
    output.result.rt_profile.push_back({"No. 1", 0.0, 0.1, 2, 0.9, 0.8, 1.0});
    output.result.regions.push_back({"MFRC", 0.0, -6e-4, 0.01, 0.6});
    output.result.voidages.push_back({"A", 0.4, 0.01, 12});
    output.result.flux.push_back({0.1, 1.2e-5, 1.2e-5, 0.0});
    return output;
  }

  std::mutex mu_;
  std::condition_variable gate_cv_;
  std::vector<std::string> runs_;
};

// ---------------------------------------------------------------- fixture

// A real server on 127.0.0.1:<free port> over a store in a temp directory.
class ServiceFixture : public ::testing::Test {
 protected:
  void StartServer(JobRunner runner) {
    dir_ = std::filesystem::temp_directory_path() /
           ("hxdem_service_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    auto store = JobStore::Open((dir_ / "jobs.sqlite").string());
    ASSERT_TRUE(store.ok()) << store.status().message();
    JobManagerOptions options;
    options.data_dir = dir_.string();
    options.poll_interval = 200ms;
    options.log = [](const std::string&) {};
    auto manager = JobManager::Start(std::move(store.value()), std::move(runner), options);
    ASSERT_TRUE(manager.ok()) << manager.status().message();
    manager_ = std::move(manager.value());
    service_ = std::make_unique<SimulationsService>(manager_.get());

    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_TRUE(server_ != nullptr);
    ASSERT_GT(port, 0);
    channel_ = grpc::CreateChannel("127.0.0.1:" + std::to_string(port),
                                   grpc::InsecureChannelCredentials());
    stub_ = v1::Simulations::NewStub(channel_);
  }

  void TearDown() override {
    if (manager_) manager_->BeginShutdown();
    if (server_) server_->Shutdown(std::chrono::system_clock::now() + 2s);
    if (manager_) manager_->Shutdown();
    server_.reset();
    service_.reset();
    manager_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  grpc::Status Submit(const v1::Case& c, v1::Job* job, const std::string& request_id = "",
                      std::map<std::string, std::string> labels = {}) {
    v1::SubmitJobRequest request;
    *request.mutable_case_() = c;
    request.set_request_id(request_id);
    request.mutable_labels()->insert(labels.begin(), labels.end());
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + 10s);
    return stub_->SubmitJob(&context, request, job);
  }

  grpc::Status Get(const std::string& id, v1::Job* job) {
    v1::GetJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    return stub_->GetJob(&context, request, job);
  }

  // Reads a whole WatchJob stream (bounded by `deadline`).
  grpc::Status Watch(const std::string& id, std::vector<v1::JobEvent>* events,
                     std::chrono::seconds deadline = 30s) {
    v1::WatchJobRequest request;
    request.set_job_id(id);
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + deadline);
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    while (reader->Read(&event)) events->push_back(event);
    return reader->Finish();
  }

  // Polls GetJob until `pred` holds; false after `timeout`.
  template <typename Pred>
  bool WaitFor(const std::string& id, Pred pred, std::chrono::milliseconds timeout,
               v1::Job* job) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until) {
      if (Get(id, job).ok() && pred(*job)) return true;
      std::this_thread::sleep_for(10ms);
    }
    return false;
  }

  std::filesystem::path dir_;
  std::unique_ptr<JobManager> manager_;
  std::unique_ptr<SimulationsService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Simulations::Stub> stub_;
};

class ServiceTest : public ServiceFixture {
 protected:
  void SetUp() override { StartServer(fake_.AsRunner()); }
  FakeRunner fake_;
};

bool IsFinished(const v1::Job& job) {
  return job.state() == v1::JOB_STATE_SUCCEEDED || job.state() == v1::JOB_STATE_FAILED ||
         job.state() == v1::JOB_STATE_CANCELLED;
}

// ---------------------------------------------------------------- tests

TEST_F(ServiceTest, SubmitWatchResults) {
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
  // 150 ms of reports every 20 ms, throttled to one per 250 ms: 1 or 2 events.
  EXPECT_GE(progress_events, 1);
  EXPECT_LE(progress_events, 3);

  v1::GetResultsRequest request;
  request.set_job_id(job.id());
  v1::JobResults results;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResults(&context, request, &results).ok());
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

TEST_F(ServiceTest, WatchingAFinishedJobReturnsItsFinalStateAtOnce) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  std::vector<v1::JobEvent> events;
  const auto start = Clock::now();
  ASSERT_TRUE(Watch(job.id(), &events).ok());
  EXPECT_LT(Clock::now() - start, 1s);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].job().state(), v1::JOB_STATE_SUCCEEDED);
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

TEST_F(ServiceTest, CancelledQueuedJobNeverStarts) {
  fake_.hold_at_gate = true;  // the single worker is busy with the first job
  v1::Job busy, queued;
  ASSERT_TRUE(Submit(TinyCase(), &busy).ok());
  ASSERT_TRUE(WaitFor(busy.id(), [](const v1::Job& j) { return j.state() == v1::JOB_STATE_RUNNING; },
                      5s, &busy));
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
  ASSERT_TRUE(WaitFor(job.id(), [](const v1::Job& j) { return j.state() == v1::JOB_STATE_RUNNING; },
                      5s, &job));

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

  v1::GetResultsRequest results_request;
  results_request.set_job_id(job.id());
  v1::JobResults results;
  grpc::ClientContext results_context;
  grpc::Status s = stub_->GetResults(&results_context, results_request, &results);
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

TEST_F(ServiceTest, EightConcurrentWatchersAllSeeTheTerminalState) {
  fake_.duration = 600ms;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  std::vector<std::thread> threads;
  std::vector<v1::JobState> last(8, v1::JOB_STATE_UNSPECIFIED);
  std::vector<grpc::Status> statuses(8);
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&, i] {
      std::vector<v1::JobEvent> events;
      statuses[i] = Watch(job.id(), &events);
      if (!events.empty() && events.back().has_job()) last[i] = events.back().job().state();
    });
  }
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(statuses[i].ok()) << i << ": " << statuses[i].error_message();
    EXPECT_EQ(last[i], v1::JOB_STATE_SUCCEEDED) << "watcher " << i;
  }
}

TEST_F(ServiceTest, DisconnectedWatcherCostsNothing) {
  fake_.duration = 500ms;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  {
    v1::WatchJobRequest request;
    request.set_job_id(job.id());
    grpc::ClientContext context;
    auto reader = stub_->WatchJob(&context, request);
    v1::JobEvent event;
    ASSERT_TRUE(reader->Read(&event));  // the current Job
    context.TryCancel();
    while (reader->Read(&event)) {
    }
    EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The job goes on and finishes normally.
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  EXPECT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED);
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

// Downloads the job's artifact; returns the bytes and the first chunk.
grpc::Status Download(v1::Simulations::Stub* stub, const std::string& id, std::string* bytes,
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

TEST_F(ServiceTest, DownloadedArtifactMatchesFileAndChecksum) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 5s, &job));
  std::string bytes;
  v1::ArtifactChunk first;
  int chunks = 0;
  ASSERT_TRUE(Download(stub_.get(), job.id(), &bytes, &first, &chunks).ok());
  EXPECT_EQ(chunks, 3);  // 150 KiB in 64 KiB chunks
  EXPECT_EQ(first.total_size(), static_cast<int64_t>(bytes.size()));
  EXPECT_EQ(first.filename(), "results.h5");
  EXPECT_EQ(first.sha256(), Sha256Hex(bytes));

  std::ifstream in(dir_ / "jobs" / job.id() / "results.h5", std::ios::binary);
  const std::string on_disk((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, on_disk);
}

TEST_F(ServiceTest, ResultsOfAnUnfinishedJobAreAFailedPrecondition) {
  fake_.duration = 60s;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  v1::GetResultsRequest request;
  request.set_job_id(job.id());
  v1::JobResults results;
  grpc::ClientContext context;
  grpc::Status s = stub_->GetResults(&context, request, &results);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_TRUE(s.error_message().find("QUEUED") != std::string::npos ||
              s.error_message().find("RUNNING") != std::string::npos)
      << s.error_message();
}

TEST_F(ServiceTest, ShutdownPutsTheRunningJobBackInTheQueue) {
  fake_.duration = 60s;
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), [](const v1::Job& j) { return j.state() == v1::JOB_STATE_RUNNING; },
                      5s, &job));
  const auto start = Clock::now();
  manager_->Shutdown();
  EXPECT_LT(Clock::now() - start, 1s);
  Result<JobRecord> record = manager_->GetRecord(job.id());
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(record->state, JobState::kQueued);
  EXPECT_TRUE(record->error.empty());
}

TEST_F(ServiceFixture, FailedRunIsFailedWithTheEngineMessage) {
  StartServer([](const v1::Case&, const std::string&, const ProgressObserver&,
                 const std::atomic<bool>*) -> Result<JobRunOutput> {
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

// ---------------------------------------------------------------- units

TEST(Sha256Test, Fips180Vectors) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // One million 'a', fed in uneven pieces to exercise the buffering.
  Sha256 hasher;
  const std::string piece(997, 'a');
  size_t fed = 0;
  while (fed + piece.size() <= 1000000) {
    hasher.Update(piece);
    fed += piece.size();
  }
  hasher.Update(std::string(1000000 - fed, 'a'));
  EXPECT_EQ(hasher.FinalHex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(GrpcStatusTest, EveryStoreCodeMapsToItsGrpcCode) {
  EXPECT_TRUE(ToGrpcStatus(Status::Ok()).ok());
  EXPECT_EQ(ToGrpcStatus(Status::InvalidArgument("x")).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(ToGrpcStatus(Status::NotFound("x")).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ToGrpcStatus(Status::AlreadyExists("x")).error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_EQ(ToGrpcStatus(Status::FailedPrecondition("x")).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(ToGrpcStatus(Status::Cancelled("x")).error_code(), grpc::StatusCode::CANCELLED);
  grpc::Status internal = ToGrpcStatus(Status::Internal("disk full at /var/x"));
  EXPECT_EQ(internal.error_code(), grpc::StatusCode::INTERNAL);
  EXPECT_EQ(internal.error_message(), "disk full at /var/x");
}

TEST(DaemonFlagsTest, FlagsOverrideEnvironmentOverrideDefaults) {
  auto no_env = [](const char*) -> const char* { return nullptr; };
  auto defaults = ParseDaemonFlags({}, no_env);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->listen, "127.0.0.1:50051");
  EXPECT_EQ(defaults->workers, 1);

  auto env = [](const char* name) -> const char* {
    return std::string(name) == "HXDEM_LISTEN" ? "0.0.0.0:6000" : nullptr;
  };
  EXPECT_EQ(ParseDaemonFlags({}, env)->listen, "0.0.0.0:6000");
  auto flags = ParseDaemonFlags({"--listen", "127.0.0.1:0", "--workers=3", "--max-steps", "99"}, env);
  ASSERT_TRUE(flags.ok()) << flags.status().message();
  EXPECT_EQ(flags->listen, "127.0.0.1:0");
  EXPECT_EQ(flags->workers, 3);
  EXPECT_EQ(flags->max_steps, 99);

  auto bad = ParseDaemonFlags({"--workers", "zero"}, no_env);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("--workers"), std::string::npos);
  auto unknown = ParseDaemonFlags({"--wrokers", "2"}, no_env);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("--wrokers"), std::string::npos);
  EXPECT_FALSE(ParseDaemonFlags({"--listen", "localhost"}, no_env).ok());
  EXPECT_FALSE(ParseDaemonFlags({"--threads"}, no_env).ok());
}

// ---------------------------------------------------------------- engine

#ifdef HXDEM_HAVE_ENGINE_RUNNER
class EngineServiceTest : public ServiceFixture {
 protected:
  void SetUp() override { StartServer(EngineJobRunner(RunJobOptions{})); }
};

TEST_F(EngineServiceTest, TinyCaseSubmitWatchResultsDownload) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  std::vector<v1::JobEvent> events;
  ASSERT_TRUE(Watch(job.id(), &events, 120s).ok());
  ASSERT_FALSE(events.empty());
  ASSERT_EQ(events.back().job().state(), v1::JOB_STATE_SUCCEEDED) << events.back().job().error();
  std::set<int> phases;
  for (const v1::JobEvent& e : events) {
    if (e.has_progress()) phases.insert(e.progress().phase());
  }
  EXPECT_TRUE(phases.count(v1::PHASE_DISCHARGING)) << "no discharge progress seen";

  v1::GetResultsRequest request;
  request.set_job_id(job.id());
  v1::JobResults results;
  grpc::ClientContext context;
  ASSERT_TRUE(stub_->GetResults(&context, request, &results).ok());
  EXPECT_GT(results.stats().particles(), 50);
  EXPECT_GT(results.tracers_total(), 0);
  EXPECT_EQ(results.tracers_size(), results.tracers_total());
  EXPECT_EQ(results.stats().time_scale(), 2000.0);
  EXPECT_FALSE(results.stats().engine_version().empty());

  std::string bytes;
  v1::ArtifactChunk first;
  int chunks = 0;
  ASSERT_TRUE(Download(stub_.get(), job.id(), &bytes, &first, &chunks).ok());
  EXPECT_EQ(first.total_size(), static_cast<int64_t>(bytes.size()));
  EXPECT_EQ(first.sha256(), Sha256Hex(bytes));
  Result<FileDigest> on_disk = Sha256File((dir_ / "jobs" / job.id() / "results.h5").string());
  ASSERT_TRUE(on_disk.ok());
  EXPECT_EQ(on_disk->sha256, first.sha256());
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));  // HDF5 signature
}
#endif

}  // namespace
}  // namespace hxdem::server
