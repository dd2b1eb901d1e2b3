// Tests of hxdem::server::JobStore against real SQLite files in a temp directory:
// create/get and the job life cycle (claim, cancel, finish, requeue).
// Schema, listing and concurrency tests are in store_{schema,list,concurrency}_test.cc.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tests/server/store_test_fixture.h"

namespace hxdem::server::store_test {
namespace {

// ---- Create / Get ------------------------------------------------------------

TEST_F(JobStoreTest, CreateThenGetRoundTripsAndSurvivesReopen) {
  std::unique_ptr<JobStore> store = OpenStore();
  ASSERT_NE(store, nullptr);
  JobRecord job = NewJob(R"({"width":3.0})", 7);
  job.labels = {{"study", "fig7"}, {"owner", "ana"}};
  job.request_id = "req-42";
  JobRecord created = MustCreate(store.get(), job);

  EXPECT_EQ(created.id.size(), 18u);
  EXPECT_EQ(created.id.rfind("j-", 0), 0u);
  EXPECT_EQ(created.state, JobState::kQueued);
  EXPECT_EQ(created.created_ms, clock_.load());
  EXPECT_EQ(created.updated_ms, clock_.load());
  EXPECT_EQ(created.attempts, 0);

  store.reset();
  store = OpenStore();
  Result<JobRecord> got = store->Get(created.id);
  ASSERT_OK(got);
  EXPECT_EQ(got->case_json, job.case_json);
  EXPECT_EQ(got->case_hash, job.case_hash);
  EXPECT_EQ(got->priority, 7);
  EXPECT_EQ(got->request_id, "req-42");
  EXPECT_EQ(got->labels, job.labels);
  EXPECT_EQ(got->state, JobState::kQueued);

  Result<std::vector<JobEvent>> events = store->Events(created.id);
  ASSERT_OK(events);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ(events->front().note, "created");
}

TEST_F(JobStoreTest, UnknownIdIsNotFoundEverywhere) {
  std::unique_ptr<JobStore> store = OpenStore();
  const std::string id = "j-ffffffffffffffff";
  EXPECT_EQ(store->Get(id).status().code(), Status::Code::kNotFound);
  EXPECT_NE(store->Get(id).status().message().find(id), std::string::npos);
  EXPECT_EQ(store->RequestCancel(id).status().code(), Status::Code::kNotFound);
  EXPECT_EQ(store->SaveProgress(id, "{}").code(), Status::Code::kNotFound);
  EXPECT_EQ(store->Finish(id, JobState::kSucceeded, "", "{}", "").code(), Status::Code::kNotFound);
  EXPECT_EQ(store->Events(id).status().code(), Status::Code::kNotFound);
}

TEST_F(JobStoreTest, CreateRejectsEmptyCaseAndEmptyLabelKey) {
  std::unique_ptr<JobStore> store = OpenStore();
  bool created = true;
  Result<JobRecord> r = store->Create(NewJob(""), &created);
  EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
  EXPECT_FALSE(created);
  JobRecord job = NewJob("{}");
  job.labels[""] = "x";
  EXPECT_EQ(store->Create(job, nullptr).status().code(), Status::Code::kInvalidArgument);
  EXPECT_EQ(store->CountQueued().value(), 0);
}

TEST_F(JobStoreTest, RequestIdMakesCreateIdempotent) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = NewJob(R"({"case":1})");
  job.request_id = "req-1";
  JobRecord first = MustCreate(store.get(), job);

  clock_ += 5000;  // a client retry, later
  bool created = true;
  Result<JobRecord> again = store->Create(job, &created);
  ASSERT_OK(again);
  EXPECT_FALSE(created);
  EXPECT_EQ(again->id, first.id);
  EXPECT_EQ(again->created_ms, first.created_ms);

  JobRecord other = NewJob(R"({"case":2})");
  other.request_id = "req-1";
  Result<JobRecord> clash = store->Create(other, &created);
  ASSERT_FALSE(clash.ok());
  EXPECT_EQ(clash.status().code(), Status::Code::kAlreadyExists);
  EXPECT_NE(clash.status().message().find("request_id \"req-1\" was already used for a different case"),
            std::string::npos)
      << clash.status().message();

  // No request_id: every Create is a new job, even for the same case.
  JobRecord anon = NewJob(R"({"case":1})");
  EXPECT_NE(MustCreate(store.get(), anon).id, MustCreate(store.get(), anon).id);
  EXPECT_EQ(store->CountQueued().value(), 3);
}

// CreateBatch: every job its own outcome, in order, from one transaction.
TEST_F(JobStoreTest, CreateBatchGivesEachJobItsOutcome) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord before = NewJob(R"({"case":1})");
  before.request_id = "req-old";
  const JobRecord old = MustCreate(store.get(), before);  // 1 queued

  std::vector<JobRecord> batch;
  batch.push_back(NewJob(R"({"case":2})"));  // new: created (2 queued)
  batch.back().request_id = "req-a";
  batch.push_back(NewJob(R"({"case":2})"));  // the same request_id earlier in the batch
  batch.back().request_id = "req-a";
  batch.push_back(before);                   // an earlier job's retry
  batch.push_back(NewJob(R"({"case":3})"));  // the same request_id, another case
  batch.back().request_id = "req-old";
  batch.push_back(NewJob(""));               // invalid: its own error
  batch.push_back(NewJob(R"({"case":4})"));  // new: created (3 queued, the limit)
  batch.push_back(NewJob(R"({"case":5})"));  // new, beyond the limit
  std::vector<Result<NewJobOutcome>> out = store->CreateBatch(batch, /*max_queued=*/3);
  ASSERT_EQ(out.size(), batch.size());
  using Kind = NewJobOutcome::Kind;
  ASSERT_OK(out[0]);
  EXPECT_EQ(out[0]->kind, Kind::kCreated);
  ASSERT_OK(out[1]);
  EXPECT_EQ(out[1]->kind, Kind::kExisting);
  EXPECT_EQ(out[1]->job.id, out[0]->job.id);
  EXPECT_TRUE(out[1]->same_case);
  ASSERT_OK(out[2]);
  EXPECT_EQ(out[2]->kind, Kind::kExisting);
  EXPECT_EQ(out[2]->job.id, old.id);
  EXPECT_TRUE(out[2]->same_case);
  ASSERT_OK(out[3]);
  EXPECT_EQ(out[3]->kind, Kind::kExisting);
  EXPECT_FALSE(out[3]->same_case);
  ASSERT_FALSE(out[4].ok());
  EXPECT_EQ(out[4].status().code(), Status::Code::kInvalidArgument);
  ASSERT_OK(out[5]);
  EXPECT_EQ(out[5]->kind, Kind::kCreated);
  ASSERT_OK(out[6]);
  EXPECT_EQ(out[6]->kind, Kind::kQueueFull);
  EXPECT_EQ(out[6]->queued, 3);
  EXPECT_EQ(store->CountQueued().value(), 3);
  Result<JobRecord> stored = store->Get(out[5]->job.id);
  ASSERT_OK(stored);
  EXPECT_EQ(stored->case_json, R"({"case":4})");
}

// CreateBatch returns a created job without reading its row back: what it
// returns must be exactly what Get then reads.
TEST_F(JobStoreTest, CreateBatchReturnsTheJobAsStored) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = NewJob(R"({"case":9})", /*priority=*/4);
  job.request_id = "req-9";
  job.owner = "alice";
  job.labels = {{"study", "k100"}, {"seed", "3"}};
  std::vector<JobRecord> batch{job};
  std::vector<Result<NewJobOutcome>> out = store->CreateBatch(batch);
  ASSERT_EQ(out.size(), 1u);
  ASSERT_OK(out[0]);
  ASSERT_EQ(out[0]->kind, NewJobOutcome::Kind::kCreated);
  const JobRecord& made = out[0]->job;
  Result<JobRecord> stored = store->Get(made.id);
  ASSERT_OK(stored);
  const JobRecord& s = stored.value();
  EXPECT_EQ(made.id, s.id);
  EXPECT_EQ(made.state, s.state);
  EXPECT_EQ(made.case_json, s.case_json);
  EXPECT_EQ(made.case_hash, s.case_hash);
  EXPECT_EQ(made.labels, s.labels);
  EXPECT_EQ(made.priority, s.priority);
  EXPECT_EQ(made.request_id, s.request_id);
  EXPECT_EQ(made.owner, s.owner);
  EXPECT_EQ(made.created_ms, s.created_ms);
  EXPECT_EQ(made.updated_ms, s.updated_ms);
  EXPECT_EQ(made.started_ms, s.started_ms);
  EXPECT_EQ(made.finished_ms, s.finished_ms);
  EXPECT_EQ(made.attempts, s.attempts);
  EXPECT_EQ(made.cancel_requested, s.cancel_requested);
  EXPECT_EQ(made.progress_json, s.progress_json);
  EXPECT_EQ(made.error, s.error);
  EXPECT_EQ(made.checkpoint_path, s.checkpoint_path);
  EXPECT_EQ(made.heartbeat_ms, s.heartbeat_ms);
  EXPECT_EQ(made.interruptions, s.interruptions);
  EXPECT_EQ(made.created_ms, clock_.load());
}

TEST_F(JobStoreTest, FindByRequestIdReturnsTheJobCreatedWithIt) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = NewJob(R"({"case":1})");
  job.request_id = "req-7";
  const JobRecord created = MustCreate(store.get(), job);
  MustCreate(store.get(), NewJob(R"({"case":1})"));  // no request_id

  Result<std::optional<JobRecord>> found = store->FindByRequestId("req-7");
  ASSERT_OK(found);
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ(found.value()->id, created.id);
  EXPECT_EQ(found.value()->state, JobState::kQueued);

  Result<std::optional<JobRecord>> unknown = store->FindByRequestId("req-8");
  ASSERT_OK(unknown);
  EXPECT_FALSE(unknown->has_value());
  // "" is "no request_id", never a key that matches the anonymous jobs.
  Result<std::optional<JobRecord>> empty = store->FindByRequestId("");
  ASSERT_OK(empty);
  EXPECT_FALSE(empty->has_value());
}

// ---- Claiming, cancelling, finishing -----------------------------------------

TEST_F(JobStoreTest, ClaimsHighestPriorityThenOldest) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<std::string> ids;
  for (int32_t priority : {0, 5, 5, 0, -1}) {
    ids.push_back(MustCreate(store.get(), NewJob("{}", priority)).id);
    clock_ += 10;
  }
  // Same priority and same millisecond: creation order decides.
  JobRecord same_ms_a = MustCreate(store.get(), NewJob("{}", 9));
  JobRecord same_ms_b = MustCreate(store.get(), NewJob("{}", 9));

  const std::vector<std::string> expected = {same_ms_a.id, same_ms_b.id, ids[1], ids[2],
                                             ids[0],       ids[3],       ids[4]};
  for (const std::string& want : expected) {
    clock_ += 1;
    Result<std::optional<JobRecord>> got = store->ClaimNext();
    ASSERT_OK(got);
    ASSERT_TRUE(got->has_value());
    EXPECT_EQ(got.value()->id, want);
    EXPECT_EQ(got.value()->state, JobState::kRunning);
    EXPECT_EQ(got.value()->started_ms, clock_.load());
    EXPECT_EQ(got.value()->attempts, 1);
  }
  Result<std::optional<JobRecord>> none = store->ClaimNext();
  ASSERT_OK(none);
  EXPECT_FALSE(none->has_value());
  EXPECT_EQ(store->CountQueued().value(), 0);
}

TEST_F(JobStoreTest, CancelledQueuedJobIsNeverClaimed) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{}", 100));
  clock_ += 3;
  Result<JobRecord> cancelled = store->RequestCancel(job.id);
  ASSERT_OK(cancelled);
  EXPECT_EQ(cancelled->state, JobState::kCancelled);
  EXPECT_EQ(cancelled->finished_ms, clock_.load());

  Result<std::optional<JobRecord>> claimed = store->ClaimNext();
  ASSERT_OK(claimed);
  EXPECT_FALSE(claimed->has_value());
  EXPECT_EQ(store->Finish(job.id, JobState::kSucceeded, "", "{}", "").code(),
            Status::Code::kFailedPrecondition);
  // Cancelling again is a no-op that reports the job as it is.
  Result<JobRecord> again = store->RequestCancel(job.id);
  ASSERT_OK(again);
  EXPECT_EQ(again->state, JobState::kCancelled);
  EXPECT_EQ(store->Events(job.id)->size(), 2u);
}

TEST_F(JobStoreTest, CancelRunningJobSetsFlagUntilWorkerFinishes) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{}"));
  ASSERT_TRUE(store->ClaimNext()->has_value());

  Result<JobRecord> flagged = store->RequestCancel(job.id);
  ASSERT_OK(flagged);
  EXPECT_EQ(flagged->state, JobState::kRunning);
  EXPECT_TRUE(flagged->cancel_requested);

  ASSERT_OK(store->Finish(job.id, JobState::kCancelled, "stopped at t = 12.5 s", "", ""));
  Result<JobRecord> done = store->Get(job.id);
  ASSERT_OK(done);
  EXPECT_EQ(done->state, JobState::kCancelled);
  EXPECT_EQ(done->error, "stopped at t = 12.5 s");

  Result<std::vector<JobEvent>> events = store->Events(job.id);
  ASSERT_OK(events);
  std::vector<std::string> notes;
  for (const JobEvent& e : events.value()) notes.push_back(e.note);
  EXPECT_EQ(notes, (std::vector<std::string>{"created", "claimed (attempt 1)", "cancel requested",
                                             "stopped at t = 12.5 s"}));
}

TEST_F(JobStoreTest, FinishStoresResultsAndGuardsItsState) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{}"));
  EXPECT_EQ(store->SaveProgress(job.id, R"({"t":1})").code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ(store->Finish(job.id, JobState::kSucceeded, "", "{}", "").code(),
            Status::Code::kFailedPrecondition);
  ASSERT_TRUE(store->ClaimNext()->has_value());

  ASSERT_OK(store->SaveProgress(job.id, R"({"t":1})"));
  ASSERT_OK(store->SaveProgress(job.id, R"({"t":2})"));
  ASSERT_OK(store->SaveCheckpoint(job.id, "/data/ckpt/j.h5"));
  EXPECT_EQ(store->Finish(job.id, JobState::kRunning, "", "", "").code(), Status::Code::kInvalidArgument);

  clock_ += 60'000;
  ASSERT_OK(store->Finish(job.id, JobState::kSucceeded, "", R"({"rows":[[1,2]]})", "/data/j.h5"));
  Result<JobRecord> done = store->Get(job.id);
  ASSERT_OK(done);
  EXPECT_EQ(done->state, JobState::kSucceeded);
  EXPECT_EQ(done->progress_json, R"({"t":2})");
  EXPECT_EQ(done->checkpoint_path, "/data/ckpt/j.h5");
  EXPECT_EQ(done->results_json, R"({"rows":[[1,2]]})");
  EXPECT_EQ(done->artifact_path, "/data/j.h5");
  EXPECT_EQ(done->finished_ms, clock_.load());

  // Terminal is final.
  EXPECT_EQ(store->SaveProgress(job.id, "{}").code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ(store->Finish(job.id, JobState::kFailed, "x", "", "").code(), Status::Code::kFailedPrecondition);
  EXPECT_EQ(store->RequestCancel(job.id)->state, JobState::kSucceeded);
}

// GetJob reads a job without its results (a Job carries none): every field
// but results_json as the whole read has it, and results_json empty.
TEST_F(JobStoreTest, AReadWithoutResultsIsTheWholeRowLessTheResults) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = NewJob(R"({"name":"paper"})");
  job.labels = {{"study", "k"}};
  job = MustCreate(store.get(), job);
  ASSERT_TRUE(store->ClaimNext()->has_value());
  ASSERT_OK(store->SaveProgress(job.id, R"({"t":2})"));
  ASSERT_OK(store->SaveCheckpoint(job.id, "/data/ckpt/j.h5"));
  ASSERT_OK(store->Finish(job.id, JobState::kSucceeded, "", R"({"rows":[[1,2]]})", "/data/j.h5"));
  Result<JobRecord> whole = store->Get(job.id);
  Result<JobRecord> lean = store->Get(job.id, JobStore::Fields::kWithoutResults);
  ASSERT_OK(whole);
  ASSERT_OK(lean);
  EXPECT_EQ(whole->results_json, R"({"rows":[[1,2]]})");
  EXPECT_EQ(lean->results_json, "");
  JobRecord expected = whole.value();
  expected.results_json.clear();
  const JobRecord& got = lean.value();
  EXPECT_EQ(got.id, expected.id);
  EXPECT_EQ(got.state, expected.state);
  EXPECT_EQ(got.case_json, expected.case_json);
  EXPECT_EQ(got.case_hash, expected.case_hash);
  EXPECT_EQ(got.labels, expected.labels);
  EXPECT_EQ(got.progress_json, expected.progress_json);
  EXPECT_EQ(got.artifact_path, expected.artifact_path);
  EXPECT_EQ(got.checkpoint_path, expected.checkpoint_path);
  EXPECT_EQ(got.created_ms, expected.created_ms);
  EXPECT_EQ(got.finished_ms, expected.finished_ms);
  EXPECT_EQ(got.attempts, expected.attempts);
  EXPECT_EQ(got.owner, expected.owner);
  EXPECT_EQ(store->Get("j-0000000000000000", JobStore::Fields::kWithoutResults).status().code(),
            Status::Code::kNotFound);
}

TEST_F(JobStoreTest, FailureWithoutReasonIsStillRecorded) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{}"));
  ASSERT_TRUE(store->ClaimNext()->has_value());
  ASSERT_OK(store->Finish(job.id, JobState::kFailed, "", "", ""));
  Result<JobRecord> failed = store->Get(job.id);
  ASSERT_OK(failed);
  EXPECT_EQ(failed->state, JobState::kFailed);
  EXPECT_NE(failed->error.find("without a reason"), std::string::npos) << failed->error;
}

TEST_F(JobStoreTest, RequeueInterruptedRunsJobsAgainButHonoursCancels) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord a = MustCreate(store.get(), NewJob("{\"a\":1}", 2));
  JobRecord b = MustCreate(store.get(), NewJob("{\"b\":1}", 1));
  JobRecord c = MustCreate(store.get(), NewJob("{\"c\":1}", 0));
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(store->ClaimNext()->has_value());
  ASSERT_OK(store->SaveCheckpoint(a.id, "/ckpt/a"));
  ASSERT_OK(store->Finish(c.id, JobState::kSucceeded, "", "{}", "/c.h5"));
  ASSERT_OK(store->RequestCancel(b.id));

  // The server dies; a new one opens the file.
  store.reset();
  store = OpenStore();
  Result<std::vector<std::string>> requeued = store->RequeueInterrupted();
  ASSERT_OK(requeued);
  EXPECT_EQ(requeued.value(), std::vector<std::string>{a.id});
  EXPECT_EQ(store->Get(b.id)->state, JobState::kCancelled);
  EXPECT_EQ(store->Get(c.id)->state, JobState::kSucceeded);

  Result<JobRecord> queued = store->Get(a.id);
  ASSERT_OK(queued);
  EXPECT_EQ(queued->state, JobState::kQueued);
  EXPECT_EQ(queued->checkpoint_path, "/ckpt/a");
  EXPECT_EQ(store->CountQueued().value(), 1);

  Result<std::optional<JobRecord>> again = store->ClaimNext();
  ASSERT_OK(again);
  ASSERT_TRUE(again->has_value());
  EXPECT_EQ(again.value()->id, a.id);
  EXPECT_EQ(again.value()->attempts, 2);
  EXPECT_EQ(again.value()->checkpoint_path, "/ckpt/a");
}

TEST_F(JobStoreTest, RecoverCrashedCountsInterruptionsAndFailsAJobAtTheCap) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord poison = MustCreate(store.get(), NewJob("{\"poison\":1}"));
  for (int attempt = 1; attempt <= 3; ++attempt) {
    Result<std::optional<JobRecord>> claimed = store->ClaimNext();
    ASSERT_OK(claimed);
    ASSERT_TRUE(claimed->has_value()) << "attempt " << attempt;
    EXPECT_EQ(claimed.value()->heartbeat_ms, clock_.load()) << "a claim is a heartbeat";
    clock_ += 5000;
    ASSERT_OK(store->SaveProgress(poison.id, "{}"));
    EXPECT_EQ(store->Get(poison.id)->heartbeat_ms, clock_.load()) << "so is a progress report";
    clock_ += 7000;  // the server dies 7 s after the last heartbeat
    store.reset();
    store = OpenStore();
    Result<Recovery> recovered = store->RecoverCrashed(3);
    ASSERT_OK(recovered);
    const JobRecord after = store->Get(poison.id).value();
    EXPECT_EQ(after.interruptions, attempt);
    EXPECT_NE(after.last_interruption.find("attempt " + std::to_string(attempt) + ", 7 s after"),
              std::string::npos)
        << after.last_interruption;
    if (attempt < 3) {
      EXPECT_EQ(recovered->requeued, std::vector<std::string>{poison.id});
      EXPECT_EQ(after.state, JobState::kQueued);
    } else {
      EXPECT_TRUE(recovered->requeued.empty());
      EXPECT_EQ(recovered->failed, std::vector<std::string>{poison.id});
      EXPECT_EQ(after.state, JobState::kFailed);
      EXPECT_EQ(after.error.rfind("interrupted 3 times (last: the server died during attempt 3", 0), 0u)
          << after.error;
      EXPECT_FALSE(store->ClaimNext()->has_value());
    }
  }
}

// A job that writes a checkpoint in every attempt makes progress each time:
// the interruptions before a checkpoint do not count, so however often the
// server dies under it, it is never failed as a poison job.
TEST_F(JobStoreTest, InterruptionsBeforeACheckpointDoNotCountTowardsTheCap) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{\"long\":1}"));
  for (int attempt = 1; attempt <= 5; ++attempt) {
    ASSERT_TRUE(store->ClaimNext()->has_value()) << "attempt " << attempt;
    if (attempt == 1) {
      store.reset();  // dies before its first checkpoint: counted
      store = OpenStore();
      ASSERT_OK(store->RecoverCrashed(3));
      EXPECT_EQ(store->Get(job.id)->interruptions, 1);
      continue;
    }
    ASSERT_OK(store->SaveCheckpoint(job.id, "/data/jobs/x/checkpoint.hxck"));
    EXPECT_EQ(store->Get(job.id)->interruptions, 0);
    store.reset();
    store = OpenStore();
    Result<Recovery> recovered = store->RecoverCrashed(3);
    ASSERT_OK(recovered);
    EXPECT_EQ(recovered->requeued, std::vector<std::string>{job.id});
    const JobRecord after = store->Get(job.id).value();
    EXPECT_EQ(after.state, JobState::kQueued);
    EXPECT_EQ(after.interruptions, 1);  // only the one since the checkpoint
    EXPECT_EQ(after.checkpoint_path, "/data/jobs/x/checkpoint.hxck");
  }
  EXPECT_EQ(store->Get(job.id)->attempts, 5);
}

TEST_F(JobStoreTest, ACleanShutdownIsNotAnInterruption) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord job = MustCreate(store.get(), NewJob("{\"j\":1}"));
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(store->ClaimNext()->has_value());
    ASSERT_OK(store->RequeueInterrupted());  // SIGTERM
    Result<Recovery> recovered = store->RecoverCrashed(3);  // the next start: nothing RUNNING
    ASSERT_OK(recovered);
    EXPECT_TRUE(recovered->requeued.empty());
  }
  EXPECT_EQ(store->Get(job.id)->interruptions, 0);
  EXPECT_EQ(store->Get(job.id)->attempts, 5);
  EXPECT_EQ(store->Get(job.id)->state, JobState::kQueued);
}

TEST_F(JobStoreTest, DeleteRemovesOnlyFinishedJobsAndRetentionFindsOldOnes) {
  std::unique_ptr<JobStore> store = OpenStore();
  JobRecord old_job = MustCreate(store.get(), NewJob("{\"a\":1}"));
  JobRecord new_job = MustCreate(store.get(), NewJob("{\"b\":1}"));
  JobRecord queued = MustCreate(store.get(), NewJob("{\"c\":1}"));
  ASSERT_OK(store->RequestCancel(old_job.id));  // finished at clock_
  clock_ += 10000;
  ASSERT_OK(store->RequestCancel(new_job.id));
  EXPECT_EQ(store->FinishedBefore(clock_, 10).value(), std::vector<std::string>{old_job.id});
  EXPECT_EQ(store->FinishedBefore(clock_ + 1, 1).value(), std::vector<std::string>{old_job.id});
  EXPECT_EQ(store->FinishedBefore(clock_ + 1, 10)->size(), 2u);

  Result<JobRecord> refused = store->Delete(queued.id);
  EXPECT_EQ(refused.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(refused.status().message().find("cancel it first"), std::string::npos);
  ASSERT_OK(store->Delete(old_job.id));
  EXPECT_EQ(store->Get(old_job.id).status().code(), Status::Code::kNotFound);
  EXPECT_EQ(store->Events(old_job.id).status().code(), Status::Code::kNotFound);
  EXPECT_EQ(store->Delete(old_job.id).status().code(), Status::Code::kNotFound);
  const std::map<JobState, int64_t> counts = store->CountByState().value();
  EXPECT_EQ(counts.at(JobState::kCancelled), 1);
  EXPECT_EQ(counts.at(JobState::kQueued), 1);
  EXPECT_EQ(counts.at(JobState::kSucceeded), 0);
}

}  // namespace
}  // namespace hxdem::server::store_test
