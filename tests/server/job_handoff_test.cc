// The engine thread's hand-off (ProgressHandOff) and the job's own thread
// at a lower priority (JobManagerOptions::job_nice): the last report gets
// through, a checkpoint is in the store before the run goes on, watchers
// see the terminal state, the nice value lands on the job's threads only,
// and a job that ends leaves none of its checkpoint files. JobManager is
// driven directly, without gRPC.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/service/job_channel.h"
#include "server/service/job_manager.h"
#include "server/service/progress_handoff.h"
#include "server/store/job_store.h"
#include "tests/server/server_test_support.h"

namespace hxdem::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

int ThreadNice() { return getpriority(PRIO_PROCESS, static_cast<id_t>(gettid())); }

v1::Progress Step(int64_t step) {
  v1::Progress p;
  p.set_phase(v1::PHASE_DISCHARGING);
  p.set_step(step);
  return p;
}

// Records a channel's events (single-threaded use).
struct RecordingWatcherForChannel : JobWatcher {
  void OnEvent(const v1::JobEvent& event) override { events.push_back(event); }
  void OnClose(const grpc::Status&) override {}
  std::vector<v1::JobEvent> events;
};

// ---------------------------------------------------------------- ProgressHandOff

TEST(ProgressHandOffTest, TheConsumerEndsWithTheLastReportInOrder) {
  constexpr int64_t kReports = 20000;
  ProgressHandOff handoff;
  std::thread producer([&] {
    for (int64_t i = 1; i <= kReports; ++i) handoff.Offer(Step(i));
    handoff.Close();
  });
  std::vector<int64_t> seen;
  for (;;) {
    ProgressHandOff::Taken taken = handoff.Wait();
    if (taken.progress) seen.push_back(taken.progress->step());
    EXPECT_FALSE(taken.checkpoint);
    if (taken.closed) break;
  }
  producer.join();
  ASSERT_FALSE(seen.empty());
  // Reports may be skipped (only the newest is kept), never reordered, and
  // the last one always arrives.
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()) &&
              std::adjacent_find(seen.begin(), seen.end()) == seen.end());
  EXPECT_EQ(seen.back(), kReports);
}

TEST(ProgressHandOffTest, ACheckpointReturnsOnlyOnceRecorded) {
  ProgressHandOff handoff;
  std::atomic<bool> returned{false};
  std::thread producer([&] {
    handoff.OfferCheckpoint("/data/jobs/j-1/checkpoint.hxck");
    returned = true;
    handoff.Close();
  });
  ProgressHandOff::Taken taken = handoff.Wait();
  ASSERT_TRUE(taken.checkpoint);
  EXPECT_EQ(*taken.checkpoint, "/data/jobs/j-1/checkpoint.hxck");
  std::this_thread::sleep_for(100ms);
  EXPECT_FALSE(returned.load()) << "OfferCheckpoint returned before the checkpoint was recorded";
  handoff.CheckpointRecorded();
  while (!taken.closed) taken = handoff.Wait();
  producer.join();
  EXPECT_TRUE(returned.load());
}

TEST(ProgressHandOffTest, CloseWithNothingOfferedWakesTheConsumer) {
  ProgressHandOff handoff;
  std::thread producer([&] {
    std::this_thread::sleep_for(50ms);
    handoff.Close();
  });
  ProgressHandOff::Taken taken = handoff.Wait();
  producer.join();
  EXPECT_TRUE(taken.closed);
  EXPECT_FALSE(taken.progress);
}

v1::Progress InPhase(v1::Phase phase, int64_t step) {
  v1::Progress p = Step(step);
  p.set_phase(phase);
  return p;
}

TEST(ProgressHandOffTest, TheFirstReportOfEveryPhaseSurvivesASlowConsumer) {
  // Four phases offered before the consumer wakes once: the newest alone
  // would skip settling and discharging altogether.
  ProgressHandOff handoff;
  handoff.Offer(InPhase(v1::PHASE_FILLING, 1));
  handoff.Offer(InPhase(v1::PHASE_FILLING, 2));
  handoff.Offer(InPhase(v1::PHASE_SETTLING, 3));
  handoff.Offer(InPhase(v1::PHASE_DISCHARGING, 4));
  handoff.Offer(InPhase(v1::PHASE_DISCHARGING, 5));
  handoff.Offer(InPhase(v1::PHASE_ANALYSING, 6));
  ProgressHandOff::Taken taken = handoff.Wait();
  std::vector<int64_t> starts;
  for (const auto& p : taken.phase_starts) starts.push_back(p->step());
  EXPECT_EQ(starts, (std::vector<int64_t>{1, 3, 4, 6}));
  ASSERT_TRUE(taken.progress);
  EXPECT_EQ(taken.progress->step(), 6);
  // Taken once: a report of a phase already entered is no phase start.
  handoff.Offer(InPhase(v1::PHASE_ANALYSING, 7));
  taken = handoff.Wait();
  EXPECT_TRUE(taken.phase_starts.empty());
  ASSERT_TRUE(taken.progress);
  EXPECT_EQ(taken.progress->step(), 7);
}

TEST(JobChannelTest, ANewPhaseGoesOutInsideTheThrottleInterval) {
  JobChannel channel(v1::Job(), std::chrono::hours(1));
  RecordingWatcherForChannel watcher;
  channel.Subscribe(&watcher);
  channel.PublishProgress(InPhase(v1::PHASE_SETTLING, 1));     // first report: out
  channel.PublishProgress(InPhase(v1::PHASE_SETTLING, 2));     // same phase, inside the hour: dropped
  channel.PublishProgress(InPhase(v1::PHASE_DISCHARGING, 3));  // new phase: out
  channel.PublishProgress(InPhase(v1::PHASE_DISCHARGING, 4));  // dropped
  std::vector<int64_t> steps;
  for (const v1::JobEvent& e : watcher.events) {
    if (e.has_progress()) steps.push_back(e.progress().step());
  }
  EXPECT_EQ(steps, (std::vector<int64_t>{1, 3}));
  ASSERT_TRUE(channel.LatestProgress());
  EXPECT_EQ(channel.LatestProgress()->step(), 4);  // the latest is kept for GetJob and new watchers
  channel.Unsubscribe(&watcher);
}

// ---------------------------------------------------------------- JobManager

// Records what a JobWatcher receives.
class RecordingWatcher : public JobWatcher {
 public:
  void OnEvent(const v1::JobEvent& event) override {
    std::lock_guard<std::mutex> lock(mu_);
    events_.push_back(event);
  }
  void OnClose(const grpc::Status&) override {}
  std::vector<v1::JobEvent> events() {
    std::lock_guard<std::mutex> lock(mu_);
    return events_;
  }

 private:
  std::mutex mu_;
  std::vector<v1::JobEvent> events_;
};

// What the scripted runner saw from inside the job.
struct Seen {
  std::atomic<int> runner_nice{-100}, child_nice{-100};
  std::string checkpoint_in_store;  // the record's checkpoint_path when saved() returned
};

class JobHandOffTest : public ::testing::Test {
 protected:
  static constexpr int64_t kLastStep = 500;

  // A job that reports steps 1..kLastStep as fast as it can, records a
  // checkpoint, waits for `gate_`, and succeeds.
  JobRunner Runner() {
    return [this](const v1::Case&, const std::string& out_dir, const ProgressCallback& progress,
                  const std::atomic<bool>* stop, const JobCheckpoints& checkpoints) -> Result<JobRunOutput> {
      seen_.runner_nice = ThreadNice();
      std::thread child([this] { seen_.child_nice = ThreadNice(); });  // as OpenMP's team would be
      child.join();
      for (int64_t i = 1; i <= kLastStep; ++i) progress(Step(i));
      std::filesystem::create_directories(out_dir);
      const std::string checkpoint = out_dir + "/checkpoint.hxck";
      std::ofstream(checkpoint) << "state";
      // As a job of two replicas leaves them once the first is finished (RunJob).
      std::ofstream(checkpoint + ".replica-0") << "replica 0";
      std::ofstream(checkpoint + ".replica-1") << "replica 1";
      checkpoints.saved(checkpoint);
      Result<JobRecord> record = manager_->GetRecord(std::filesystem::path(out_dir).filename().string());
      if (record.ok()) seen_.checkpoint_in_store = record->checkpoint_path;
      ++gates_reached_;
      while (!gate_ && !stop->load()) std::this_thread::sleep_for(5ms);
      if (stop->load()) return Status::Cancelled("stopped");
      if (fail_) return Status::Internal("the engine failed (scripted)");
      JobRunOutput out;
      out.artifact_path = out_dir + "/results.h5";
      std::ofstream(out.artifact_path) << "results";
      return out;
    };
  }

  void Start(int job_nice) {
    dir_ = test_support::FreshTestDir("hxdem_handoff_test");
    auto store = JobStore::Open(":memory:");
    ASSERT_TRUE(store.ok()) << store.status().message();
    JobManagerOptions options;
    options.data_dir = dir_.string();
    options.job_nice = job_nice;
    options.watch_interval = 1ms;
    options.log = [](const std::string&) {};
    auto manager = JobManager::Start(std::move(store).value(), Runner(), options);
    ASSERT_TRUE(manager.ok()) << manager.status().message();
    manager_ = std::move(manager).value();
  }

  void TearDown() override {
    gate_ = true;
    manager_.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // Submits the tiny case; its id.
  std::string SubmitOne() {
    std::atomic<bool> done{false};
    std::string id;
    manager_->Submit(test_support::TinyCase(), {}, 0, "", "", [&](Result<NewJobOutcome> outcome) {
      if (outcome.ok()) id = outcome->job.id;
      done = true;
    });
    while (!done) std::this_thread::sleep_for(1ms);
    return id;
  }

  // Polls GetJob until `pred` holds; false after 20 s.
  template <typename Pred>
  bool WaitFor(const std::string& id, Pred pred, v1::Job* job) {
    for (const auto until = Clock::now() + 20s; Clock::now() < until; std::this_thread::sleep_for(5ms)) {
      Result<v1::Job> got = manager_->GetJob(id, false);
      if (got.ok() && pred(got.value())) {
        *job = got.value();
        return true;
      }
    }
    return false;
  }

  std::filesystem::path dir_;
  std::unique_ptr<JobManager> manager_;
  std::atomic<bool> gate_{false};
  std::atomic<bool> fail_{false};  // the run fails after the gate

  // The files a job's checkpoints left in its directory.
  std::vector<std::string> CheckpointFiles(const std::string& id) {
    std::vector<std::string> files;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir_ / "jobs" / id, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("checkpoint.hxck", 0) == 0) files.push_back(name);
    }
    std::sort(files.begin(), files.end());
    return files;
  }
  std::atomic<int> gates_reached_{0};  // runs that got to the gate

  // Waits until `n` runs got to the gate; false after 20 s.
  bool WaitForGate(int n) {
    for (const auto until = Clock::now() + 20s; Clock::now() < until; std::this_thread::sleep_for(2ms)) {
      if (gates_reached_.load() >= n) return true;
    }
    return false;
  }
  Seen seen_;
};

TEST_F(JobHandOffTest, TheLastProgressAndTheTerminalStateReachGetJobAndWatchers) {
  Start(/*job_nice=*/0);
  const std::string id = SubmitOne();
  ASSERT_FALSE(id.empty());
  RecordingWatcher watcher;
  ASSERT_TRUE(manager_->Watch(id, &watcher).ok());
  v1::Job job;
  ASSERT_TRUE(WaitForGate(1));
  // The runner is at the gate: its last report went through the hand-off.
  ASSERT_TRUE(WaitFor(id, [](const v1::Job& j) { return j.progress().step() == kLastStep; }, &job))
      << "GetJob's progress stopped at step " << job.progress().step();
  EXPECT_EQ(job.state(), v1::JOB_STATE_RUNNING);
  // The checkpoint was in the store when saved() returned to the engine.
  EXPECT_EQ(seen_.checkpoint_in_store, (dir_ / "jobs" / id / "checkpoint.hxck").string());
  gate_ = true;
  ASSERT_TRUE(WaitFor(id, [](const v1::Job& j) { return j.state() == v1::JOB_STATE_SUCCEEDED; }, &job))
      << v1::JobState_Name(job.state()) << " " << job.error();
  for (const auto until = Clock::now() + 5s; Clock::now() < until; std::this_thread::sleep_for(5ms)) {
    const std::vector<v1::JobEvent> events = watcher.events();
    if (!events.empty() && IsTerminalEvent(events.back())) break;
  }
  const std::vector<v1::JobEvent> events = watcher.events();
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().has_job() && events.back().job().state() == v1::JOB_STATE_SUCCEEDED)
      << "the watcher's last event is not the terminal job";
  int64_t last_step = 0;
  for (const v1::JobEvent& e : events) {
    if (e.has_progress()) {
      EXPECT_GT(e.progress().step(), last_step) << "progress out of order";
      last_step = e.progress().step();
    }
  }
  EXPECT_TRUE(CheckpointFiles(id).empty()) << "a finished job keeps no checkpoint or replica file";
}

TEST_F(JobHandOffTest, TheJobsThreadsRunAtJobNiceAndTheServersDoNot) {
  const int base = ThreadNice();  // the manager's threads start from this thread's
  Start(/*job_nice=*/7);
  const std::string id = SubmitOne();
  ASSERT_FALSE(id.empty());
  gate_ = true;
  v1::Job job;
  ASSERT_TRUE(WaitFor(id, [](const v1::Job& j) { return j.state() == v1::JOB_STATE_SUCCEEDED; }, &job))
      << v1::JobState_Name(job.state()) << " " << job.error();
  EXPECT_EQ(seen_.runner_nice.load(), std::min(base + 7, 19));
  EXPECT_EQ(seen_.child_nice.load(), std::min(base + 7, 19)) << "a thread the engine starts inherits it";
  EXPECT_EQ(ThreadNice(), base) << "only the job's threads are lowered";
}

TEST_F(JobHandOffTest, JobNiceZeroLeavesTheJobAtTheServersPriority) {
  const int base = ThreadNice();
  Start(/*job_nice=*/0);
  gate_ = true;
  const std::string id = SubmitOne();
  v1::Job job;
  ASSERT_TRUE(WaitFor(id, [](const v1::Job& j) { return j.state() == v1::JOB_STATE_SUCCEEDED; }, &job));
  EXPECT_EQ(seen_.runner_nice.load(), base);
}

// A job of several replicas that is cancelled or fails leaves none of its
// checkpoint files; one stopped by a shutdown keeps them all to resume.
TEST_F(JobHandOffTest, ACancelledOrFailedJobLeavesNoReplicaFiles) {
  Start(/*job_nice=*/0);
  v1::Job job;

  const std::string cancelled = SubmitOne();
  ASSERT_TRUE(WaitForGate(1));
  EXPECT_EQ(CheckpointFiles(cancelled),
            (std::vector<std::string>{"checkpoint.hxck", "checkpoint.hxck.replica-0", "checkpoint.hxck.replica-1"}));
  ASSERT_TRUE(manager_->Cancel(cancelled).ok());
  ASSERT_TRUE(WaitFor(cancelled, [](const v1::Job& j) { return j.state() == v1::JOB_STATE_CANCELLED; }, &job));
  EXPECT_TRUE(CheckpointFiles(cancelled).empty()) << "left: " << CheckpointFiles(cancelled).size() << " files";

  fail_ = true;
  const std::string failed = SubmitOne();
  ASSERT_TRUE(WaitForGate(2));
  gate_ = true;
  ASSERT_TRUE(WaitFor(failed, [](const v1::Job& j) { return j.state() == v1::JOB_STATE_FAILED; }, &job));
  EXPECT_TRUE(CheckpointFiles(failed).empty()) << "left: " << CheckpointFiles(failed).size() << " files";

  gate_ = false;
  fail_ = false;
  const std::string stopped = SubmitOne();
  ASSERT_TRUE(WaitForGate(3));
  manager_->Shutdown();
  EXPECT_EQ(CheckpointFiles(stopped).size(), 3u) << "a job stopped by a shutdown keeps its files to resume";
}

TEST(JobManagerOptionsTest, JobNiceOutOfRangeIsRefused) {
  auto store = JobStore::Open(":memory:");
  ASSERT_TRUE(store.ok());
  JobManagerOptions options;
  options.data_dir = test_support::FreshTestDir("hxdem_handoff_test").string();
  options.job_nice = 20;
  auto manager = JobManager::Start(
      std::move(store).value(),
      [](const v1::Case&, const std::string&, const ProgressCallback&, const std::atomic<bool>*,
         const JobCheckpoints&) -> Result<JobRunOutput> { return Status::Internal("not run"); },
      options);
  ASSERT_FALSE(manager.ok());
  EXPECT_EQ(manager.status().code(), Status::Code::kInvalidArgument);
  EXPECT_NE(manager.status().message().find("--job-nice"), std::string::npos) << manager.status().message();
  std::error_code ec;
  std::filesystem::remove_all(options.data_dir, ec);
}

}  // namespace
}  // namespace hxdem::server
