// Tests of hxdem::server::JobStore against real SQLite files in a temp directory.

#include "server/store/job_store.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/store/sqlite_db.h"

namespace hxdem::server {
namespace {

namespace fs = std::filesystem;

// ASSERT_OK for Status and Result: prints the store's message on failure.
#define ASSERT_OK(expr)                             \
  do {                                              \
    const auto& _r = (expr);                        \
    ASSERT_TRUE(_r.ok()) << StatusOf(_r).message(); \
  } while (0)

const Status& StatusOf(const Status& s) { return s; }
template <typename T>
const Status& StatusOf(const Result<T>& r) {
  return r.status();
}

JobRecord NewJob(const std::string& case_json, int32_t priority = 0) {
  JobRecord job;
  job.case_json = case_json;
  job.case_hash = "hash:" + case_json;
  job.priority = priority;
  return job;
}

class JobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "hxdem_store_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "jobs.db").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // A store on path_ whose clock is clock_ [ms].
  std::unique_ptr<JobStore> OpenStore(bool fsync = true) {
    JobStoreOptions options;
    options.now_ms = [this] { return clock_.load(); };
    options.fsync_every_commit = fsync;
    Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_, options);
    EXPECT_TRUE(store.ok()) << store.status().message();
    return store.ok() ? std::move(store).value() : nullptr;
  }

  JobRecord MustCreate(JobStore* store, JobRecord job) {
    bool created = false;
    Result<JobRecord> r = store->Create(std::move(job), &created);
    EXPECT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(created);
    return r.ok() ? r.value() : JobRecord{};
  }

  fs::path dir_;
  std::string path_;
  std::atomic<int64_t> clock_{1'700'000'000'000};
};

// ---- Opening and migrations --------------------------------------------------

TEST_F(JobStoreTest, OpenCreatesLatestSchemaInWalMode) {
  ASSERT_NE(OpenStore(), nullptr);
  Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
  ASSERT_OK(db);
  Result<int64_t> version = db.value()->QueryInt("PRAGMA user_version");
  ASSERT_OK(version);
  EXPECT_EQ(version.value(), JobStore::SchemaVersion());
  Result<Statement> mode = db.value()->Prepare("PRAGMA journal_mode");
  ASSERT_OK(mode);
  ASSERT_TRUE(mode->Step().value());
  EXPECT_EQ(mode->ColumnText(0), "wal");
}

// The v1 layout exactly as the first hxdemd wrote it; written here by hand so a
// later edit of schema.cc cannot silently change what "v1" means to this test.
constexpr const char* kV1Schema = R"sql(
  PRAGMA application_id = 1213745747;
  CREATE TABLE jobs (
    seq INTEGER PRIMARY KEY, id TEXT NOT NULL UNIQUE,
    state TEXT NOT NULL CHECK (state IN ('QUEUED','RUNNING','SUCCEEDED','FAILED','CANCELLED')),
    case_json TEXT NOT NULL, case_hash TEXT NOT NULL DEFAULT '', priority INTEGER NOT NULL DEFAULT 0,
    request_id TEXT, created_ms INTEGER NOT NULL, started_ms INTEGER NOT NULL DEFAULT 0,
    finished_ms INTEGER NOT NULL DEFAULT 0, updated_ms INTEGER NOT NULL, error TEXT NOT NULL DEFAULT '',
    cancel_requested INTEGER NOT NULL DEFAULT 0, attempts INTEGER NOT NULL DEFAULT 0,
    progress_json TEXT NOT NULL DEFAULT '', results_json TEXT NOT NULL DEFAULT '',
    artifact_path TEXT NOT NULL DEFAULT '');
  CREATE UNIQUE INDEX jobs_by_request_id ON jobs (request_id) WHERE request_id IS NOT NULL;
  CREATE INDEX jobs_newest_first ON jobs (created_ms DESC, seq DESC);
  CREATE TABLE job_labels (job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    key TEXT NOT NULL, value TEXT NOT NULL, PRIMARY KEY (job_id, key)) WITHOUT ROWID;
  CREATE INDEX job_labels_by_value ON job_labels (key, value, job_id);
  INSERT INTO jobs (id, state, case_json, case_hash, priority, request_id, created_ms, updated_ms, attempts,
                    results_json, finished_ms)
    VALUES ('j-00000000000000a1', 'SUCCEEDED', '{"v":1}', 'h1', 3, 'req-1', 1000, 2000, 1, '{"rows":[]}', 2000),
           ('j-00000000000000a2', 'QUEUED', '{"v":2}', 'h2', 0, NULL, 1500, 1500, 0, '', 0);
  INSERT INTO job_labels VALUES ('j-00000000000000a1', 'study', 'fig7');
  PRAGMA user_version = 1;
)sql";

TEST_F(JobStoreTest, MigratesV1DatabaseAndKeepsItsJobs) {
  {
    Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
    ASSERT_OK(db);
    ASSERT_OK(db.value()->Exec(kV1Schema));
  }
  std::unique_ptr<JobStore> store = OpenStore();
  ASSERT_NE(store, nullptr);

  Result<JobRecord> old = store->Get("j-00000000000000a1");
  ASSERT_OK(old);
  EXPECT_EQ(old->state, JobState::kSucceeded);
  EXPECT_EQ(old->case_json, "{\"v\":1}");
  EXPECT_EQ(old->request_id, "req-1");
  EXPECT_EQ(old->priority, 3);
  EXPECT_EQ(old->results_json, "{\"rows\":[]}");
  EXPECT_EQ(old->labels.at("study"), "fig7");
  EXPECT_EQ(old->checkpoint_path, "");  // the column v2 added

  // v2 backfilled one event per old job, so Events works on them.
  Result<std::vector<JobEvent>> events = store->Events(old->id);
  ASSERT_OK(events);
  ASSERT_EQ(events->size(), 1u);
  EXPECT_EQ(events->front().to, JobState::kSucceeded);
  EXPECT_FALSE(events->front().from.has_value());

  // The migrated file is fully usable: the old queued job is claimable.
  Result<std::optional<JobRecord>> claimed = store->ClaimNext();
  ASSERT_OK(claimed);
  ASSERT_TRUE(claimed->has_value());
  EXPECT_EQ(claimed.value()->id, "j-00000000000000a2");
  EXPECT_EQ(claimed.value()->attempts, 1);

  store.reset();
  Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
  ASSERT_OK(db);
  EXPECT_EQ(db.value()->QueryInt("PRAGMA user_version").value(), JobStore::SchemaVersion());
  // Reopening an up-to-date file applies nothing and loses nothing.
  store = OpenStore();
  ASSERT_NE(store, nullptr);
  EXPECT_TRUE(store->Get("j-00000000000000a1").ok());
}

TEST_F(JobStoreTest, RefusesDatabaseFromNewerServer) {
  {
    Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
    ASSERT_OK(db);
    ASSERT_OK(db.value()->Exec("PRAGMA user_version = 99"));
  }
  Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("99"), std::string::npos) << store.status().message();
}

TEST_F(JobStoreTest, RefusesSqliteFileOfAnotherApplication) {
  {
    Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
    ASSERT_OK(db);
    ASSERT_OK(db.value()->Exec("CREATE TABLE customers (name TEXT)"));
  }
  Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kFailedPrecondition);
}

TEST_F(JobStoreTest, OpenInUnwritableDirectoryNamesThePath) {
  std::string bad = (dir_ / "no_such_dir" / "jobs.db").string();
  Result<std::unique_ptr<JobStore>> store = JobStore::Open(bad);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kInternal);
  EXPECT_NE(store.status().message().find(bad), std::string::npos) << store.status().message();
}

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

// ---- Listing -----------------------------------------------------------------

TEST_F(JobStoreTest, ListFiltersByStateAndLabelsNewestFirst) {
  std::unique_ptr<JobStore> store = OpenStore();
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    JobRecord job = NewJob("{\"i\":" + std::to_string(i) + "}", i == 0 ? 10 : 0);
    job.labels["study"] = i % 2 == 0 ? "fig7" : "fig9";
    if (i < 3) job.labels["owner"] = "ana";
    ids.push_back(MustCreate(store.get(), job).id);
    if (i != 4) clock_ += 100;  // jobs 4 and 5 share a millisecond
  }
  ASSERT_EQ(store->ClaimNext().value()->id, ids[0]);  // ids[0] RUNNING, the rest QUEUED

  auto list_ids = [&](const ListFilter& f) {
    std::vector<std::string> out;
    Result<ListPage> page = store->List(f);
    EXPECT_TRUE(page.ok()) << page.status().message();
    if (page.ok()) {
      for (const JobRecord& j : page->jobs) out.push_back(j.id);
      EXPECT_EQ(page->next_page_token, "");
    }
    return out;
  };
  EXPECT_EQ(list_ids({}), (std::vector<std::string>{ids[5], ids[4], ids[3], ids[2], ids[1], ids[0]}));

  ListFilter fig7;
  fig7.labels = {{"study", "fig7"}};
  EXPECT_EQ(list_ids(fig7), (std::vector<std::string>{ids[4], ids[2], ids[0]}));

  ListFilter fig7_ana = fig7;
  fig7_ana.labels["owner"] = "ana";  // both labels must match
  EXPECT_EQ(list_ids(fig7_ana), (std::vector<std::string>{ids[2], ids[0]}));

  ListFilter queued_fig7 = fig7;
  queued_fig7.state = JobState::kQueued;
  EXPECT_EQ(list_ids(queued_fig7), (std::vector<std::string>{ids[4], ids[2]}));

  ListFilter running;
  running.state = JobState::kRunning;
  EXPECT_EQ(list_ids(running), std::vector<std::string>{ids[0]});

  ListFilter nobody;
  nobody.labels = {{"owner", "bob"}};
  EXPECT_TRUE(list_ids(nobody).empty());

  // Listed records carry their labels.
  Result<ListPage> all = store->List({});
  ASSERT_OK(all);
  EXPECT_EQ(all->jobs.back().labels.at("owner"), "ana");
}

TEST_F(JobStoreTest, PagesThrough25JobsTenAtATime) {
  std::unique_ptr<JobStore> store = OpenStore(/*fsync=*/false);
  std::set<std::string> all;
  for (int i = 0; i < 25; ++i) {
    JobRecord job = NewJob("{}");
    job.labels["batch"] = "b1";
    all.insert(MustCreate(store.get(), job).id);
    if (i % 3 == 0) clock_ += 1;  // some share a millisecond: the cursor must split ties
  }
  ListFilter filter;
  filter.labels = {{"batch", "b1"}};
  filter.page_size = 10;
  std::vector<size_t> sizes;
  std::set<std::string> seen;
  int64_t prev_created = INT64_MAX;
  for (int pages = 0; pages < 10; ++pages) {
    Result<ListPage> page = store->List(filter);
    ASSERT_OK(page);
    sizes.push_back(page->jobs.size());
    for (const JobRecord& job : page->jobs) {
      EXPECT_TRUE(seen.insert(job.id).second) << "duplicate " << job.id;
      EXPECT_LE(job.created_ms, prev_created);
      prev_created = job.created_ms;
    }
    if (page->next_page_token.empty()) break;
    filter.page_token = page->next_page_token;
    if (pages == 0) {
      // A job created mid-listing is newer than the cursor: it never shifts later pages.
      JobRecord late = NewJob("{}");
      late.labels["batch"] = "b1";
      clock_ += 1000;
      MustCreate(store.get(), late);
    }
  }
  EXPECT_EQ(sizes, (std::vector<size_t>{10, 10, 5}));
  EXPECT_EQ(seen, all);
}

TEST_F(JobStoreTest, ListRejectsBadTokensAndPageSizes) {
  std::unique_ptr<JobStore> store = OpenStore();
  for (int i = 0; i < 3; ++i) MustCreate(store.get(), NewJob("{}"));
  ListFilter filter;
  filter.page_size = 1;
  Result<ListPage> first = store->List(filter);
  ASSERT_OK(first);
  ASSERT_FALSE(first->next_page_token.empty());

  for (const std::string& bad :
       {std::string("garbage"), std::string("zz"), std::string("7031"), first->next_page_token.substr(1)}) {
    ListFilter f = filter;
    f.page_token = bad;
    Result<ListPage> r = store->List(f);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), Status::Code::kInvalidArgument);
    EXPECT_NE(r.status().message().find("page_token"), std::string::npos);
  }
  // A token is bound to its filter.
  ListFilter other = filter;
  other.page_token = first->next_page_token;
  other.state = JobState::kQueued;
  EXPECT_EQ(store->List(other).status().code(), Status::Code::kInvalidArgument);
  // ... but not to its page size.
  ListFilter bigger = filter;
  bigger.page_token = first->next_page_token;
  bigger.page_size = 0;  // default
  Result<ListPage> rest = store->List(bigger);
  ASSERT_OK(rest);
  EXPECT_EQ(rest->jobs.size(), 2u);

  ListFilter negative;
  negative.page_size = -1;
  EXPECT_EQ(store->List(negative).status().code(), Status::Code::kInvalidArgument);
}

// ---- Concurrency -------------------------------------------------------------

constexpr int kConcurrentJobs = 200;

// Claims and finishes jobs until none is left; returns the ids it claimed.
std::vector<std::string> DrainQueue(JobStore* store, std::atomic<int>* errors) {
  std::vector<std::string> ids;
  for (;;) {
    Result<std::optional<JobRecord>> job = store->ClaimNext();
    if (!job.ok()) {
      ADD_FAILURE() << job.status().message();
      if (++*errors > 10) return ids;
      continue;  // e.g. a lock timeout: try again
    }
    if (!job->has_value()) return ids;
    ids.push_back(job.value()->id);
    if (!store->Finish(job.value()->id, JobState::kSucceeded, "", "{}", "").ok()) ++*errors;
  }
}

TEST_F(JobStoreTest, FourThreadsNeverClaimTheSameJob) {
  std::unique_ptr<JobStore> shared = OpenStore(/*fsync=*/false);
  for (int i = 0; i < kConcurrentJobs; ++i) MustCreate(shared.get(), NewJob("{}", i % 3));
  // Two threads share one JobStore (its mutex), two have their own connections
  // (SQLite's locks): both paths must hold.
  std::unique_ptr<JobStore> own1 = OpenStore(false), own2 = OpenStore(false);
  JobStore* stores[] = {shared.get(), shared.get(), own1.get(), own2.get()};
  std::vector<std::vector<std::string>> claimed(4);
  std::atomic<int> errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] { claimed[t] = DrainQueue(stores[t], &errors); });
  }
  for (std::thread& t : threads) t.join();

  EXPECT_EQ(errors.load(), 0);
  std::set<std::string> unique;
  size_t total = 0;
  for (const auto& ids : claimed) {
    total += ids.size();
    unique.insert(ids.begin(), ids.end());
  }
  EXPECT_EQ(total, static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(unique.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(shared->CountQueued().value(), 0);
}

TEST_F(JobStoreTest, TwoProcessesNeverClaimTheSameJob) {
  {
    std::unique_ptr<JobStore> setup = OpenStore(false);
    for (int i = 0; i < kConcurrentJobs; ++i) MustCreate(setup.get(), NewJob("{}"));
  }
  const std::string child_out = (dir_ / "child_ids.txt").string();
  // Fork before any store is open in this test: the child must not inherit a
  // live SQLite connection, only the file path.
  std::fflush(nullptr);  // else the child's exit could repeat the parent's buffered output
  pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    JobStoreOptions options;
    options.fsync_every_commit = false;
    Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_, options);
    if (!store.ok()) _exit(2);
    std::atomic<int> errors{0};
    std::vector<std::string> ids = DrainQueue(store.value().get(), &errors);
    std::ofstream out(child_out);
    for (const std::string& id : ids) out << id << "\n";
    out.close();
    _exit(errors.load() == 0 && out ? 0 : 1);
  }
  std::unique_ptr<JobStore> store = OpenStore(false);
  std::atomic<int> errors{0};
  std::vector<std::string> mine = DrainQueue(store.get(), &errors);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 0);
  EXPECT_EQ(errors.load(), 0);

  std::vector<std::string> theirs;
  std::ifstream in(child_out);
  for (std::string id; std::getline(in, id);) theirs.push_back(id);
  std::set<std::string> unique(mine.begin(), mine.end());
  unique.insert(theirs.begin(), theirs.end());
  EXPECT_EQ(mine.size() + theirs.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(unique.size(), static_cast<size_t>(kConcurrentJobs));
  EXPECT_EQ(store->CountQueued().value(), 0);
}

}  // namespace
}  // namespace hxdem::server
