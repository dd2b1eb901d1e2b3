// hxdemd as a process: crash recovery and clean shutdown.
//
// Starts the real daemon (HXDEMD_PATH, a compile definition) on port 0 with a
// temporary data directory, reads the bound port from its first stdout line,
// and talks to it with a real gRPC client. Needs the engine: the job is the
// tiny case of the brief (~150 particles, a few seconds).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include "hxdem/v1/service.grpc.pb.h"
#include "server/store/job_store.h"
#include "tests/server/daemon_process.h"
#include "tests/server/server_test_support.h"

namespace hxdem::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

using test_support::Bytes;
using test_support::Daemon;
using test_support::IsFinished;
using test_support::Next;
using test_support::WaitForJob;

class RestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::FreshTestDir("hxdem_restart_test");
    case_ = test_support::TinyCase();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  // The new job's id; a failed SubmitJob is a test failure.
  static std::string Submit(v1::Simulations::Stub* stub, const v1::Case& c,
                            const std::string& request_id) {
    v1::Job job;
    grpc::Status s = test_support::SubmitJob(stub, c, &job, request_id);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return job.id();
  }

  // Running and past the fill: killing now interrupts real work.
  static bool Simulating(const v1::Job& j) {
    return j.state() == v1::JOB_STATE_RUNNING && j.progress().step() > 0;
  }

  static v1::JobResults Results(v1::Simulations::Stub* stub, const std::string& id) {
    v1::JobResults results;
    grpc::Status s = test_support::GetResults(stub, id, &results);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return results;
  }

  std::filesystem::path dir_;
  v1::Case case_;
};

TEST_F(RestartTest, KilledJobRerunsAfterRestartAndMatchesAnUninterruptedRun) {
  std::string error;
  std::string interrupted_id;
  {
    Daemon first;
    ASSERT_TRUE(first.Start(dir_.string(), &error)) << error;
    auto stub = first.Connect();
    interrupted_id = Submit(stub.get(), case_, "interrupted");
    v1::Job job;
    ASSERT_TRUE(WaitForJob(stub.get(), interrupted_id, Simulating, 60s, &job))
        << "job never got going; state " << v1::JobState_Name(job.state());
    const int status = first.Stop(SIGKILL, 10s);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  }

  Daemon second;
  ASSERT_TRUE(second.Start(dir_.string(), &error)) << error;
  auto stub = second.Connect();
  v1::Job resumed;
  ASSERT_TRUE(WaitForJob(stub.get(), interrupted_id, IsFinished, 120s, &resumed));
  ASSERT_EQ(resumed.state(), v1::JOB_STATE_SUCCEEDED) << resumed.error();
  EXPECT_EQ(resumed.attempts(), 2);

  // The same case again, never interrupted.
  const std::string fresh_id = Submit(stub.get(), case_, "uninterrupted");
  ASSERT_NE(fresh_id, interrupted_id);
  v1::Job fresh;
  ASSERT_TRUE(WaitForJob(stub.get(), fresh_id, IsFinished, 120s, &fresh));
  ASSERT_EQ(fresh.state(), v1::JOB_STATE_SUCCEEDED) << fresh.error();
  EXPECT_EQ(fresh.attempts(), 1);

  const v1::JobResults a = Results(stub.get(), interrupted_id);
  const v1::JobResults b = Results(stub.get(), fresh_id);
  ASSERT_GT(a.tracers_size(), 0);
  ASSERT_EQ(a.tracers_size(), b.tracers_size());
  for (int i = 0; i < a.tracers_size(); ++i) {
    // Bitwise: NaN (a tracer that never left) must match NaN too.
    EXPECT_EQ(a.tracers(i).id(), b.tracers(i).id()) << i;
    EXPECT_EQ(std::bit_cast<uint64_t>(a.tracers(i).x0()), std::bit_cast<uint64_t>(b.tracers(i).x0()))
        << i;
    EXPECT_EQ(std::bit_cast<uint64_t>(a.tracers(i).time()),
              std::bit_cast<uint64_t>(b.tracers(i).time()))
        << "tracer " << a.tracers(i).id();
    EXPECT_EQ(std::bit_cast<uint64_t>(a.tracers(i).rt()), std::bit_cast<uint64_t>(b.tracers(i).rt()))
        << i;
  }
  EXPECT_EQ(std::bit_cast<uint64_t>(a.mean_residence_time()),
            std::bit_cast<uint64_t>(b.mean_residence_time()));
  EXPECT_EQ(a.stats().steps(), b.stats().steps());
  EXPECT_EQ(a.stats().case_hash(), b.stats().case_hash());

  const int status = second.Stop(SIGTERM, 10s);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
}

// The results with the wall-clock figures and the job's own id and file
// cleared, serialised: equal bytes are bitwise equal results (NaN too).
std::string ComparableResults(v1::JobResults r) {
  r.clear_job_id();
  r.clear_artifact();
  r.mutable_stats()->clear_wall_time();
  r.mutable_stats()->clear_particle_steps_per_second();
  for (v1::JobResults& replica : *r.mutable_replicas()) {
    replica.mutable_stats()->clear_wall_time();
    replica.mutable_stats()->clear_particle_steps_per_second();
  }
  return r.SerializeAsString();
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Waits until `path` holds `text` (the daemon's stderr log).
bool WaitForLog(const std::filesystem::path& path, const std::string& text, std::chrono::seconds timeout) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    if (ReadText(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// kill -9 in each phase with a checkpoint of that phase on disk (the test
// flags make the job write one every 500 steps and hold after the first of
// the phase, so the kill lands there); the restarted server resumes from it
// and the results are bitwise those of an uninterrupted run. A truncated
// checkpoint is detected and the job runs from zero, with the reason logged.
// The last scenario pours its bed (fill.mode FILL_MODE_POURED): killed while
// that bed settles, its checkpoint carries the pour's end time.
TEST_F(RestartTest, KilledInEachPhaseResumesFromItsCheckpointBitwise) {
  struct Scenario {
    std::string phase;
    bool truncate;
    bool poured;
  };
  const std::vector<Scenario> scenarios = {{"filling", false, false},
                                           {"settling", false, false},
                                           {"discharging", false, false},
                                           {"settling", true, false},
                                           {"settling", false, true}};
  v1::Case poured = case_;
  poured.mutable_fill()->set_mode(v1::FILL_MODE_POURED);
  std::vector<std::string> resumed_results;
  for (size_t k = 0; k < scenarios.size(); ++k) {
    const Scenario& sc = scenarios[k];
    SCOPED_TRACE("killed while " + sc.phase + (sc.truncate ? ", checkpoint truncated" : "") +
                 (sc.poured ? ", poured fill" : ""));
    const std::filesystem::path dir = dir_ / ("scenario" + std::to_string(k));
    std::filesystem::create_directories(dir);
    std::string error, id;
    {
      Daemon first;
      ASSERT_TRUE(first.Start(dir.string(), &error,
                              {"--test-checkpoint-steps", "500", "--test-hold-after-checkpoint", sc.phase},
                              (dir / "first.err").string()))
          << error;
      id = Submit(first.Connect().get(), sc.poured ? poured : case_, "");
      ASSERT_TRUE(WaitForLog(dir / "first.err", "holding after the checkpoint of phase " + sc.phase, 120s))
          << ReadText(dir / "first.err");
      const int status = first.Stop(SIGKILL, 10s);
      ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    }
    const std::filesystem::path checkpoint = dir / "jobs" / id / "checkpoint.hxck";
    ASSERT_TRUE(std::filesystem::exists(checkpoint));
    if (sc.truncate) std::filesystem::resize_file(checkpoint, std::filesystem::file_size(checkpoint) / 2);

    Daemon second;
    ASSERT_TRUE(second.Start(dir.string(), &error, {}, (dir / "second.err").string())) << error;
    auto stub = second.Connect();
    v1::Job job;
    ASSERT_TRUE(WaitForJob(stub.get(), id, IsFinished, 120s, &job));
    ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error();
    EXPECT_EQ(job.attempts(), 2);
    const std::string log = ReadText(dir / "second.err");
    std::printf("--- restarted server's log, killed while %s%s:\n%s", sc.phase.c_str(),
                sc.truncate ? " (checkpoint truncated)" : "", log.c_str());
    if (sc.truncate) {
      EXPECT_NE(log.find("checkpoint unusable, starting from zero: " + checkpoint.string() +
                         ": the checkpoint is truncated"),
                std::string::npos)
          << log;
    } else {
      EXPECT_NE(log.find("resuming from checkpoint " + checkpoint.string() + " (" + sc.phase), std::string::npos)
          << log;
      // The checkpoint was progress: this interruption is the only one counted.
      EXPECT_EQ(job.interruptions(), 1);
    }
    EXPECT_FALSE(std::filesystem::exists(checkpoint)) << "a finished job keeps no checkpoint";
    resumed_results.push_back(ComparableResults(Results(stub.get(), id)));
    if (k + 1 < scenarios.size()) continue;

    // The same cases, never interrupted, on the last server.
    std::string reference[2];
    for (const bool pour : {false, true}) {
      const std::string fresh_id = Submit(stub.get(), pour ? poured : case_, pour ? "poured" : "uninterrupted");
      v1::Job fresh;
      ASSERT_TRUE(WaitForJob(stub.get(), fresh_id, IsFinished, 120s, &fresh));
      ASSERT_EQ(fresh.state(), v1::JOB_STATE_SUCCEEDED) << fresh.error();
      const v1::JobResults r = Results(stub.get(), fresh_id);
      ASSERT_GT(r.tracers_out(), 0);
      reference[pour] = ComparableResults(r);
    }
    EXPECT_NE(reference[0], reference[1]) << "the poured bed is another bed";
    for (size_t j = 0; j < resumed_results.size(); ++j) {
      EXPECT_EQ(resumed_results[j], reference[scenarios[j].poured])
          << "scenario " << j << " (" << scenarios[j].phase << ") differs from the uninterrupted run";
    }
  }
}

// A job of two replicas killed -9 in the second one's discharge, a
// checkpoint on disk: the restarted server keeps the first replica's results
// (not run again), resumes the second from its checkpoint, and the pooled
// results are bitwise those of an uninterrupted run.
TEST_F(RestartTest, KilledInTheSecondReplicaKeepsTheFirstAndResumesBitwise) {
  v1::Case two = case_;
  two.mutable_numerics()->set_replicas(2);
  // Seeds 5 and 6: beds that settle within the default 10 s (the tiny bed of
  // seed 2 does not, on the cdt rolling model).
  two.mutable_numerics()->set_seed(5);
  const std::filesystem::path dir = dir_ / "replicas";
  std::filesystem::create_directories(dir);
  std::string error, id;
  {
    Daemon first;
    ASSERT_TRUE(first.Start(dir.string(), &error,
                            {"--test-checkpoint-steps", "500", "--test-hold-after-checkpoint", "discharging"},
                            (dir / "first.err").string()))
        << error;
    id = Submit(first.Connect().get(), two, "");
    ASSERT_TRUE(WaitForLog(dir / "first.err", "holding after the checkpoint of phase discharging", 120s))
        << ReadText(dir / "first.err");
    const int status = first.Stop(SIGKILL, 10s);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  }
  const std::filesystem::path checkpoint = dir / "jobs" / id / "checkpoint.hxck";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  ASSERT_TRUE(std::filesystem::exists(checkpoint.string() + ".replica-0"));

  Daemon second;
  ASSERT_TRUE(second.Start(dir.string(), &error, {}, (dir / "second.err").string())) << error;
  auto stub = second.Connect();
  v1::Job job;
  ASSERT_TRUE(WaitForJob(stub.get(), id, IsFinished, 120s, &job));
  ASSERT_EQ(job.state(), v1::JOB_STATE_SUCCEEDED) << job.error();
  const std::string log = ReadText(dir / "second.err");
  EXPECT_NE(log.find("replica 1/2: finished before; its results are kept"), std::string::npos) << log;
  EXPECT_NE(log.find("replica 2/2: resuming from checkpoint " + checkpoint.string() + " (discharging"),
            std::string::npos)
      << log;
  EXPECT_FALSE(std::filesystem::exists(checkpoint.string() + ".replica-0")) << "a finished job keeps none";
  const v1::JobResults resumed = Results(stub.get(), id);
  ASSERT_EQ(resumed.replica_count(), 2);

  const std::string fresh_id = Submit(stub.get(), two, "uninterrupted");
  v1::Job fresh;
  ASSERT_TRUE(WaitForJob(stub.get(), fresh_id, IsFinished, 120s, &fresh));
  ASSERT_EQ(fresh.state(), v1::JOB_STATE_SUCCEEDED) << fresh.error();
  EXPECT_EQ(ComparableResults(resumed), ComparableResults(Results(stub.get(), fresh_id)));
}

TEST_F(RestartTest, SigtermRequeuesTheRunningJobAndExitsZero) {
  std::string error;
  Daemon daemon;
  ASSERT_TRUE(daemon.Start(dir_.string(), &error)) << error;
  auto stub = daemon.Connect();
  v1::Case slow = case_;
  slow.set_time_scale(100);  // a discharge far longer than the test waits
  const std::string id = Submit(stub.get(), slow, "");
  v1::Job job;
  ASSERT_TRUE(WaitForJob(stub.get(), id, Simulating, 60s, &job));
  // An idle connection only closes when its client next polls it, so the
  // server would wait out its 5 s grace period for it; a CLI client exits.
  stub.reset();

  const auto start = Clock::now();
  const int status = daemon.Stop(SIGTERM, 10s);
  EXPECT_LT(Clock::now() - start, 2s);  // the job stops within ~0.2 s
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 0);

  // The store says QUEUED: not cancelled, not failed, ready to resume.
  auto store = JobStore::Open((dir_ / "jobs.sqlite").string());
  ASSERT_TRUE(store.ok()) << store.status().message();
  Result<JobRecord> record = (*store)->Get(id);
  ASSERT_TRUE(record.ok()) << record.status().message();
  EXPECT_EQ(record->state, JobState::kQueued);
  EXPECT_TRUE(record->error.empty()) << record->error;
  EXPECT_EQ(record->attempts, 1);
}

// grpc.health.v1 always; server reflection only with --reflection. Spoken
// with a generic stub and hand-encoded messages (Debian ships neither
// service's .proto files).
TEST_F(RestartTest, HealthCheckAlwaysAndReflectionOnlyWithTheFlag) {
  for (const bool reflection : {false, true}) {
    SCOPED_TRACE(reflection ? "--reflection" : "no flag");
    std::string error;
    Daemon daemon;
    ASSERT_TRUE(daemon.Start(dir_.string(), &error,
                             reflection ? std::vector<std::string>{"--reflection"}
                                        : std::vector<std::string>{}))
        << error;
    auto channel = daemon.Channel();
    std::string health;
    const grpc::Status healthy = test_support::HealthCheck(channel, &health);
    ASSERT_TRUE(healthy.ok()) << healthy.error_message();
    EXPECT_EQ(health, std::string("\x08\x01", 2));

    grpc::GenericStub stub(channel);
    grpc::CompletionQueue cq;
    {
      // ServerReflectionRequest{list_services: ""}: field 7, length 0.
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + 10s);
      auto call = stub.PrepareCall(
          &context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
      call->StartCall(reinterpret_cast<void*>(1));
      ASSERT_TRUE(Next(&cq));
      grpc::Status status;
      if (reflection) {
        grpc::Slice slice(std::string("\x3a\x00", 2));
        grpc::ByteBuffer request(&slice, 1);
        call->Write(request, reinterpret_cast<void*>(2));
        ASSERT_TRUE(Next(&cq));
        grpc::ByteBuffer response;
        call->Read(&response, reinterpret_cast<void*>(3));
        ASSERT_TRUE(Next(&cq));
        EXPECT_NE(Bytes(response).find("hxdem.v1.Simulations"), std::string::npos);
        call->WritesDone(reinterpret_cast<void*>(4));
        ASSERT_TRUE(Next(&cq));
      } else {
        // The server answers an unknown method once the client half-closes.
        call->WritesDone(reinterpret_cast<void*>(4));
        Next(&cq);
      }
      call->Finish(&status, reinterpret_cast<void*>(5));
      ASSERT_TRUE(Next(&cq));
      if (reflection) {
        EXPECT_TRUE(status.ok()) << status.error_message();
      } else {
        EXPECT_EQ(status.error_code(), grpc::StatusCode::UNIMPLEMENTED) << status.error_message();
      }
    }
    cq.Shutdown();
    void* tag;
    bool ok;
    while (cq.Next(&tag, &ok)) {
    }
  }
}

TEST_F(RestartTest, ASecondDaemonOnTheSameDataDirectoryRefusesToStart) {
  std::string error;
  Daemon first;
  ASSERT_TRUE(first.Start(dir_.string(), &error)) << error;
  const std::string err_path = (dir_ / "second.err").string();
  Daemon second;
  EXPECT_FALSE(second.Start(dir_.string(), &error, {}, err_path));
  std::ifstream in(err_path);
  const std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("another hxdemd (pid " + std::to_string(first.pid()) +
                         ") is already serving the data directory"),
            std::string::npos)
      << message;
  // The first one is unharmed, and once it is gone a new one may start.
  v1::Job job;
  EXPECT_EQ(test_support::GetJob(first.Connect().get(), "j-0000000000000000", &job).error_code(),
            grpc::StatusCode::NOT_FOUND);
  first.Stop(SIGKILL, 10s);
  Daemon third;
  EXPECT_TRUE(third.Start(dir_.string(), &error)) << error;
}

// A job the server dies under (kill -9 here, an OOM kill in the issue) runs
// again twice, then is FAILED instead of crash-looping the server.
TEST_F(RestartTest, AJobTheServerDiesUnderThreeTimesFails) {
  std::string error;
  std::string id;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    Daemon daemon;
    ASSERT_TRUE(daemon.Start(dir_.string(), &error)) << error;
    auto stub = daemon.Connect();
    if (attempt == 1) id = Submit(stub.get(), case_, "poison");
    v1::Job job;
    ASSERT_TRUE(WaitForJob(stub.get(), id, Simulating, 60s, &job))
        << "attempt " << attempt << ": state " << v1::JobState_Name(job.state());
    EXPECT_EQ(job.attempts(), attempt);
    EXPECT_EQ(job.interruptions(), attempt - 1);
    EXPECT_GT(job.heartbeat_unix_ms(), 0);
    daemon.Stop(SIGKILL, 10s);
  }
  Daemon last;
  ASSERT_TRUE(last.Start(dir_.string(), &error, {}, (dir_ / "last.err").string())) << error;
  v1::Job job;
  ASSERT_TRUE(test_support::GetJob(last.Connect().get(), id, &job).ok());
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(job.interruptions(), 3);
  EXPECT_EQ(job.error().rfind("interrupted 3 times (last: the server died during attempt 3, ", 0), 0u)
      << job.error();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(test_support::GetJob(last.Connect().get(), id, &job).ok() ? job.attempts() : -1, 3)
      << "the job ran a fourth time";
}

// RLIMIT_FSIZE below the size of the result file: writing it fails (EFBIG,
// not SIGXFSZ), the job is FAILED with the reason, the server lives on.
TEST_F(RestartTest, AResultFileThatCannotBeWrittenFailsTheJobNotTheServer) {
  std::string error;
  Daemon daemon;
  daemon.file_size_limit = 160 * 1024;  // the tiny case's results.h5 is ~250 KiB
  ASSERT_TRUE(daemon.Start(dir_.string(), &error)) << error;
  auto stub = daemon.Connect();
  const std::string id = Submit(stub.get(), case_, "too-big");
  v1::Job job;
  ASSERT_TRUE(WaitForJob(stub.get(), id, IsFinished, 120s, &job));
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_FALSE(job.error().empty());
  std::printf("FAILED job error: %s\n", job.error().c_str());
  EXPECT_TRUE(test_support::GetJob(stub.get(), id, &job).ok()) << "the server died";
}

TEST_F(RestartTest, HelpExitsZeroAndBadFlagExitsTwo) {
  pid_t pid = fork();
  if (pid == 0) {
    int null = open("/dev/null", O_WRONLY);
    dup2(null, STDOUT_FILENO);
    execl(HXDEMD_PATH, "hxdemd", "--help", static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);

  pid = fork();
  if (pid == 0) {
    int null = open("/dev/null", O_WRONLY);
    dup2(null, STDERR_FILENO);
    execl(HXDEMD_PATH, "hxdemd", "--workers", "0", static_cast<char*>(nullptr));
    _exit(127);
  }
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2);
}

}  // namespace
}  // namespace hxdem::server
