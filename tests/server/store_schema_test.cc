// JobStore::Open: a new file gets the latest schema, older files are migrated
// without losing jobs, and files it must not touch are refused.

#include <memory>
#include <string>

#include "server/store/sqlite_db.h"
#include "tests/server/store_test_fixture.h"

namespace hxdem::server::store_test {
namespace {

// Runs `sql` on path_ directly, as another program (or an older or newer
// hxdemd) would have written the file, before any JobStore opens it.
class JobStoreSchemaTest : public JobStoreTest {
 protected:
  void WriteRawSql(const char* sql) {
    Result<std::unique_ptr<SqliteDb>> db = SqliteDb::Open(path_);
    ASSERT_OK(db);
    ASSERT_OK(db.value()->Exec(sql));
  }
};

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

// PrepareCached: one compiled statement per SQL text, reset when handed
// back; a nested use of the same text gets its own; one put back in the
// middle of its rows holds no read snapshot.
TEST_F(JobStoreTest, PrepareCachedKeepsOneStatementPerSql) {
  Result<std::unique_ptr<SqliteDb>> opened = SqliteDb::Open(path_);
  ASSERT_OK(opened);
  SqliteDb* db = opened.value().get();
  ASSERT_OK(db->Exec("PRAGMA journal_mode = WAL; CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)"));
  const std::string sql = "SELECT x FROM t WHERE x >= ? ORDER BY x";
  for (int64_t from = 1; from <= 3; ++from) {
    Result<Statement> stmt = db->PrepareCached(sql);
    ASSERT_OK(stmt);
    stmt->Bind(1, from);
    ASSERT_TRUE(stmt->Step().value());
    EXPECT_EQ(stmt->ColumnInt(0), from) << "a reused statement kept an old binding or cursor";
  }
  EXPECT_EQ(db->cached_statements(), 1u);

  Result<Statement> outer = db->PrepareCached(sql);
  ASSERT_OK(outer);
  outer->Bind(1, int64_t{1});
  ASSERT_TRUE(outer->Step().value());
  EXPECT_EQ(outer->ColumnInt(0), 1);
  {
    Result<Statement> inner = db->PrepareCached(sql);  // the cached one is out: a fresh one
    ASSERT_OK(inner);
    inner->Bind(1, int64_t{3});
    ASSERT_TRUE(inner->Step().value());
    EXPECT_EQ(inner->ColumnInt(0), 3);
  }
  ASSERT_TRUE(outer->Step().value());
  EXPECT_EQ(outer->ColumnInt(0), 2) << "the nested use disturbed the outer cursor";
  EXPECT_EQ(db->cached_statements(), 1u);
  { Statement gone = std::move(outer).value(); }  // handed back after 2 of 3 rows

  // Another connection writes; a read snapshot left open by the statement
  // handed back would hide the new row.
  Result<std::unique_ptr<SqliteDb>> other = SqliteDb::Open(path_);
  ASSERT_OK(other);
  ASSERT_OK(other.value()->Exec("INSERT INTO t VALUES (4)"));
  Result<int64_t> count = db->QueryInt("SELECT COUNT(*) FROM t");
  ASSERT_OK(count);
  EXPECT_EQ(count.value(), 4);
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

TEST_F(JobStoreSchemaTest, MigratesV1DatabaseAndKeepsItsJobs) {
  ASSERT_NO_FATAL_FAILURE(WriteRawSql(kV1Schema));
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
  // The tables v5 added take groups.
  GroupRecord group;
  group.spec_json = "{}";
  Result<GroupRecord> g = store->CreateGroup(group, {NewJob("{\"v\":3}")}, {"{}"}, nullptr);
  ASSERT_OK(g);
  EXPECT_EQ(store->GetGroup(g->id).value().members.size(), 1u);
}

TEST_F(JobStoreSchemaTest, RefusesDatabaseFromNewerServer) {
  ASSERT_NO_FATAL_FAILURE(WriteRawSql("PRAGMA user_version = 99"));
  Result<std::unique_ptr<JobStore>> store = JobStore::Open(path_);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), Status::Code::kFailedPrecondition);
  EXPECT_NE(store.status().message().find("99"), std::string::npos) << store.status().message();
}

TEST_F(JobStoreSchemaTest, RefusesSqliteFileOfAnotherApplication) {
  ASSERT_NO_FATAL_FAILURE(WriteRawSql("CREATE TABLE customers (name TEXT)"));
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

}  // namespace
}  // namespace hxdem::server::store_test
