// Faults and housekeeping in the service: a store write that fails at the
// end of a job (disk full, injected through an SQLite VFS) still ends every
// watch with a terminal state; a burst of submissions on a slow disk shares
// commits; DeleteJob, retention and GetServerInfo.
#include <gtest/gtest.h>

#include <cstdio>

#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/faulty_vfs.h"
#include "tests/server/service_fixture.h"

namespace hxdem::server::service_test {
namespace {

class FaultTest : public ServiceFixture {
 protected:
  void SetUp() override {
    faulty_vfs::RegisterFaultyVfs();
    faulty_vfs::fail_writes = 0;
    store_options_.vfs = "faulty";
    fake_.hold_at_gate = true;
    StartServer(fake_.AsRunner());
  }
  void TearDown() override {
    faulty_vfs::fail_writes = 0;  // let shutdown write again
    ServiceFixture::TearDown();
  }

  // Submits a job held at the fake runner's gate, starts a watcher and waits
  // until it has the first event; then makes `failures` writes fail and opens
  // the gate. Returns the watcher's events once its stream has ended.
  std::vector<v1::JobEvent> RunWithFailingWrites(int failures, std::string* id, grpc::Status* end) {
    v1::Job job;
    EXPECT_TRUE(Submit(TinyCase(), &job).ok());
    *id = job.id();
    EXPECT_TRUE(WaitFor(job.id(), IsRunning, 10s, &job));
    std::mutex mu;
    std::vector<v1::JobEvent> events;
    std::thread watcher([&] {
      v1::WatchJobRequest request;
      request.set_job_id(*id);
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + 30s);
      auto reader = stub_->WatchJob(&context, request);
      v1::JobEvent event;
      while (reader->Read(&event)) {
        std::lock_guard<std::mutex> lock(mu);
        events.push_back(event);
      }
      *end = reader->Finish();
    });
    for (int i = 0; i < 1000; ++i) {
      {
        std::lock_guard<std::mutex> lock(mu);
        if (!events.empty()) break;
      }
      std::this_thread::sleep_for(5ms);
    }
    faulty_vfs::fail_writes = failures;
    fake_.OpenGate();
    watcher.join();
    return events;
  }

  FakeRunner fake_;
};

TEST_F(FaultTest, DiskFullAtTheFinalWriteRecordsFailedAndWatchersSeeIt) {
  std::string id;
  grpc::Status end;
  // The first write of the SUCCEEDED record fails; the smaller FAILED one fits.
  const std::vector<v1::JobEvent> events = RunWithFailingWrites(1, &id, &end);
  EXPECT_TRUE(end.ok()) << end.error_message();
  EXPECT_GE(faulty_vfs::failed_writes.load(), 1);
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_job());
  const v1::Job& last = events.back().job();
  EXPECT_EQ(last.state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(last.error().find("could not record it"), std::string::npos) << last.error();
  EXPECT_NE(last.error().find("disk"), std::string::npos) << last.error();  // SQLite: "database or disk is full"
  v1::Job stored;
  ASSERT_TRUE(Get(id, &stored).ok());
  EXPECT_EQ(stored.state(), v1::JOB_STATE_FAILED);
  EXPECT_EQ(stored.error(), last.error());
}

TEST_F(FaultTest, NoWriteAtAllStillEndsTheWatchAndGetJobWithFailed) {
  std::string id;
  grpc::Status end;
  const std::vector<v1::JobEvent> events = RunWithFailingWrites(-1, &id, &end);
  EXPECT_TRUE(end.ok()) << end.error_message();
  ASSERT_FALSE(events.empty());
  ASSERT_TRUE(events.back().has_job());
  EXPECT_EQ(events.back().job().state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(events.back().job().error().find("could not be recorded either"), std::string::npos)
      << events.back().job().error();
  v1::Job now;
  ASSERT_TRUE(Get(id, &now).ok());
  EXPECT_EQ(now.state(), v1::JOB_STATE_FAILED);
  std::vector<v1::JobEvent> late;
  ASSERT_TRUE(Watch(id, &late, 5s).ok());  // a watch started afterwards ends at once too
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].job().state(), v1::JOB_STATE_FAILED);
}

// A burst of submissions on a slow disk is group-committed: the jobs that
// arrive while one commit syncs share the next one, instead of queueing one
// sync each behind the store (docs/operations.md, "Load").
TEST_F(FaultTest, ABurstOfSubmitsSharesCommits) {
  constexpr int kClients = 16;
  faulty_vfs::sync_delay_ms = 50;
  const int syncs_before = faulty_vfs::syncs.load();
  std::vector<std::string> ids(kClients);
  std::vector<std::thread> clients;
  for (int i = 0; i < kClients; ++i) {
    clients.emplace_back([&, i] {
      v1::Job job;
      grpc::Status s = Submit(TinyCase(), &job, "burst-" + std::to_string(i));
      EXPECT_TRUE(s.ok()) << s.error_message();
      ids[i] = job.id();
    });
  }
  for (std::thread& t : clients) t.join();
  const int syncs = faulty_vfs::syncs.load() - syncs_before;
  faulty_vfs::sync_delay_ms = 0;
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), static_cast<size_t>(kClients));
  // One commit per job would sync at least kClients times (the worker's claim
  // of the first job adds one); a 50 ms sync leaves time for all to arrive.
  EXPECT_GE(syncs, 1);
  EXPECT_LE(syncs, kClients / 2) << "the burst was not batched";
  // Each got its own job, written: an idempotent retry returns it.
  for (int i = 0; i < kClients; ++i) {
    v1::Job again;
    ASSERT_TRUE(Submit(TinyCase(), &again, "burst-" + std::to_string(i)).ok());
    EXPECT_EQ(again.id(), ids[i]);
  }
}

class HousekeepingTest : public ServiceFixture {
 protected:
  void SetUp() override {
    // Jobs finish "3 days ago" by the store's clock; retention keeps 1 day.
    store_options_.now_ms = [] {
      return std::chrono::duration_cast<std::chrono::milliseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count() -
             3LL * 24 * 3600 * 1000;
    };
    retain_days_ = 1;
    StartServer(fake_.AsRunner());
  }
  FakeRunner fake_;
};

TEST_F(HousekeepingTest, DeleteJobRemovesAFinishedJobAndItsFiles) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 10s, &job));
  ASSERT_TRUE(std::filesystem::exists(dir_ / "jobs" / job.id() / "results.h5"));
  v1::DeleteJobRequest request;
  request.set_job_id(job.id());
  v1::DeleteJobResponse response;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub_->DeleteJob(&ctx, request, &response).ok());
  EXPECT_EQ(response.freed_bytes(), 150 * 1024);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "jobs" / job.id()));
  EXPECT_EQ(Get(job.id(), &job).error_code(), grpc::StatusCode::NOT_FOUND);

  fake_.hold_at_gate = true;  // a running job cannot be deleted
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  grpc::ClientContext again;
  request.set_job_id(job.id());
  const grpc::Status refused = stub_->DeleteJob(&again, request, &response);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_NE(refused.error_message().find("cancel it first"), std::string::npos);
  fake_.OpenGate();
}

TEST_F(HousekeepingTest, RetentionDeletesJobsFinishedLongerAgoThanRetainDays) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 10s, &job));
  Result<int> deleted = manager_->DeleteExpired();
  ASSERT_TRUE(deleted.ok()) << deleted.status().message();
  EXPECT_EQ(deleted.value(), 1);
  EXPECT_EQ(Get(job.id(), &job).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "jobs" / job.id()));
}

TEST_F(HousekeepingTest, ServerInfoReportsDiskUseCountsAndLimits) {
  v1::Job job;
  ASSERT_TRUE(Submit(TinyCase(), &job).ok());
  ASSERT_TRUE(WaitFor(job.id(), IsFinished, 10s, &job));
  v1::ServerInfo info;
  grpc::ClientContext ctx;
  ASSERT_TRUE(stub_->GetServerInfo(&ctx, v1::GetServerInfoRequest(), &info).ok());
  EXPECT_GE(info.data_bytes(), 150 * 1024);  // the result file, plus the database
  EXPECT_GT(info.free_bytes(), 0);
  EXPECT_EQ(info.jobs_by_state().at("SUCCEEDED"), 1);
  EXPECT_EQ(info.jobs_by_state().at("QUEUED"), 0);
  EXPECT_EQ(info.retain_days(), 1);
  EXPECT_EQ(info.max_interruptions(), 3);
  EXPECT_EQ(info.max_particles(), casefile::Limits{}.max_particles);
  EXPECT_FALSE(info.tokens_required());
  EXPECT_TRUE(info.caller_is_admin());
  EXPECT_FALSE(info.version().empty());
}

TEST_F(HousekeepingTest, LabelsAreBoundedInNumberAndSize) {
  std::map<std::string, std::string> many;
  // snprintf and emplace: GCC 12 warns (-Wrestrict, a false positive) on
  // "k" + std::to_string(i) and on assigning "v" to the map's string.
  for (int i = 0; i < 65; ++i) {
    char key[16];
    std::snprintf(key, sizeof key, "k%d", i);
    many.emplace(key, "v");
  }
  v1::Job job;
  grpc::Status s = Submit(TinyCase(), &job, "", many);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("65 labels; at most 64"), std::string::npos) << s.error_message();
  s = Submit(TinyCase(), &job, "", {{"k", std::string(2000, 'x')}});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("at most 1024"), std::string::npos) << s.error_message();
  EXPECT_TRUE(Submit(TinyCase(), &job, "", {{"study", "k-sweep"}}).ok());
}

}  // namespace
}  // namespace hxdem::server::service_test
