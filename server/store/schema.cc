#include "server/store/schema.h"

#include <string>
#include <vector>

#include "server/store/sqlite_db.h"

namespace hxdem::server {
namespace {

struct Migration {
  const char* description;
  std::vector<const char*> steps;
};

// Migration i (0-based) takes a database from user_version i to i + 1.
const std::vector<Migration>& Migrations() {
  static const std::vector<Migration> kMigrations = {
      {"v1: jobs and their labels",
       {
           // seq is the creation order: the tie-breaker for jobs created in the
           // same millisecond, and a cursor that never changes (an INTEGER
           // PRIMARY KEY survives VACUUM, an implicit rowid does not).
           // request_id is NULL when the client gave none, so the UNIQUE index
           // ignores those rows.
           R"sql(CREATE TABLE jobs (
                   seq              INTEGER PRIMARY KEY,
                   id               TEXT    NOT NULL UNIQUE,
                   state            TEXT    NOT NULL
                       CHECK (state IN ('QUEUED','RUNNING','SUCCEEDED','FAILED','CANCELLED')),
                   case_json        TEXT    NOT NULL,
                   case_hash        TEXT    NOT NULL DEFAULT '',
                   priority         INTEGER NOT NULL DEFAULT 0,
                   request_id       TEXT,
                   created_ms       INTEGER NOT NULL,
                   started_ms       INTEGER NOT NULL DEFAULT 0,
                   finished_ms      INTEGER NOT NULL DEFAULT 0,
                   updated_ms       INTEGER NOT NULL,
                   error            TEXT    NOT NULL DEFAULT '',
                   cancel_requested INTEGER NOT NULL DEFAULT 0,
                   attempts         INTEGER NOT NULL DEFAULT 0,
                   progress_json    TEXT    NOT NULL DEFAULT '',
                   results_json     TEXT    NOT NULL DEFAULT '',
                   artifact_path    TEXT    NOT NULL DEFAULT ''
                 ))sql",
           "CREATE UNIQUE INDEX jobs_by_request_id ON jobs (request_id) WHERE request_id IS NOT NULL",
           "CREATE INDEX jobs_newest_first ON jobs (created_ms DESC, seq DESC)",
           R"sql(CREATE TABLE job_labels (
                   job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
                   key    TEXT NOT NULL,
                   value  TEXT NOT NULL,
                   PRIMARY KEY (job_id, key)
                 ) WITHOUT ROWID)sql",
           // Label filters look rows up by (key, value).
           "CREATE INDEX job_labels_by_value ON job_labels (key, value, job_id)",
       }},
      {"v2: audit trail, checkpoints, claim and state indices",
       {
           "ALTER TABLE jobs ADD COLUMN checkpoint_path TEXT NOT NULL DEFAULT ''",
           R"sql(CREATE TABLE job_events (
                   seq        INTEGER PRIMARY KEY,
                   job_id     TEXT    NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
                   time_ms    INTEGER NOT NULL,
                   from_state TEXT,
                   to_state   TEXT    NOT NULL,
                   note       TEXT    NOT NULL DEFAULT ''
                 ))sql",
           "CREATE INDEX job_events_by_job ON job_events (job_id, seq)",
           // v1 jobs had no history: give each one event saying where it stood.
           R"sql(INSERT INTO job_events (job_id, time_ms, from_state, to_state, note)
                 SELECT id, updated_ms, NULL, state, 'history before schema v2 not recorded'
                 FROM jobs ORDER BY seq)sql",
           // ClaimNext's order; partial, so finished jobs cost the index nothing.
           "CREATE INDEX jobs_claim_order ON jobs (priority DESC, created_ms, seq) WHERE state = 'QUEUED'",
           "CREATE INDEX jobs_by_state ON jobs (state, created_ms DESC, seq DESC)",
       }},
      {"v3: job owners",
       {
           // The token name that submitted the job; '' for jobs from a server
           // without tokens (and every job before v3), which only admins see
           // once tokens are turned on.
           "ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT ''",
           "CREATE INDEX jobs_by_owner ON jobs (owner, created_ms DESC, seq DESC)",
       }},
      {"v4: heartbeats and crash counts",
       {
           // heartbeat_ms: the last sign of life of a RUNNING job (claim,
           // progress); interruptions: claims that ended with the server dying
           // (not a clean shutdown); last_interruption: what the last one was.
           "ALTER TABLE jobs ADD COLUMN heartbeat_ms INTEGER NOT NULL DEFAULT 0",
           "ALTER TABLE jobs ADD COLUMN interruptions INTEGER NOT NULL DEFAULT 0",
           "ALTER TABLE jobs ADD COLUMN last_interruption TEXT NOT NULL DEFAULT ''",
           // Retention looks finished jobs up by age.
           "CREATE INDEX jobs_by_finish ON jobs (finished_ms) WHERE finished_ms > 0",
       }},
      {"v5: job groups (sweeps)",
       {
           // A group's request_id is its own namespace (NULL: none given).
           R"sql(CREATE TABLE job_groups (
                   seq        INTEGER PRIMARY KEY,
                   id         TEXT    NOT NULL UNIQUE,
                   request_id TEXT,
                   owner      TEXT    NOT NULL DEFAULT '',
                   spec_json  TEXT    NOT NULL,
                   spec_hash  TEXT    NOT NULL DEFAULT '',
                   created_ms INTEGER NOT NULL
                 ))sql",
           "CREATE UNIQUE INDEX job_groups_by_request_id ON job_groups (request_id) WHERE request_id IS NOT NULL",
           "CREATE INDEX job_groups_newest_first ON job_groups (created_ms DESC, seq DESC)",
           // job_id has no foreign key: a member whose job was deleted
           // (DeleteJob, retention) keeps its row, so the group still lists
           // the variant and its values.
           R"sql(CREATE TABLE job_group_members (
                   group_id    TEXT    NOT NULL REFERENCES job_groups (id) ON DELETE CASCADE,
                   position    INTEGER NOT NULL,
                   job_id      TEXT    NOT NULL,
                   values_json TEXT    NOT NULL DEFAULT '',
                   PRIMARY KEY (group_id, position)
                 ) WITHOUT ROWID)sql",
           "CREATE INDEX job_group_members_by_job ON job_group_members (job_id)",
       }},
  };
  return kMigrations;
}

Status ApplyMigration(SqliteDb* db, int target_version) {
  const Migration& m = Migrations()[target_version - 1];
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  // Re-read inside the write lock: another process may have migrated meanwhile.
  Result<int64_t> version = db->QueryInt("PRAGMA user_version");
  if (!version.ok()) return version.status();
  if (version.value() >= target_version) return Status::Ok();  // rolls back an empty txn
  if (target_version == 1) {
    Status s = db->Exec("PRAGMA application_id = " + std::to_string(kJobStoreApplicationId));
    if (!s.ok()) return s;
  }
  for (const char* step : m.steps) {
    Status s = db->Exec(step);
    if (!s.ok()) {
      return Status::Internal(s.message() + " (migration to schema " + m.description + ")");
    }
  }
  Status s = db->Exec("PRAGMA user_version = " + std::to_string(target_version));
  if (!s.ok()) return s;
  return txn->Commit();
}

}  // namespace

int LatestSchemaVersion() { return static_cast<int>(Migrations().size()); }

Status MigrateToLatest(SqliteDb* db) {
  // One snapshot for the checks, so a process migrating the file concurrently
  // cannot make it look half-created.
  Result<Transaction> snapshot = Transaction::Begin(db, Transaction::Kind::kRead);
  if (!snapshot.ok()) return snapshot.status();
  Result<int64_t> version = db->QueryInt("PRAGMA user_version");
  if (!version.ok()) return version.status();
  Result<int64_t> app_id = db->QueryInt("PRAGMA application_id");
  if (!app_id.ok()) return app_id.status();
  if (version.value() > LatestSchemaVersion()) {
    return Status::FailedPrecondition(
        "job store " + db->path() + " has schema version " + std::to_string(version.value()) +
        " but this hxdemd understands versions up to " + std::to_string(LatestSchemaVersion()) +
        "; run a newer hxdemd or point it at another database file");
  }
  if (app_id.value() != 0 && app_id.value() != kJobStoreApplicationId) {
    return Status::FailedPrecondition(
        "job store " + db->path() + " is an SQLite file of another application (id " +
        std::to_string(app_id.value()) + "); point hxdemd at a new file or an hxdem job store");
  }
  if (version.value() == 0) {
    // A fresh file has no tables. One with tables but version 0 belongs to
    // someone else: creating ours beside theirs would mix two applications.
    Result<int64_t> tables = db->QueryInt("SELECT COUNT(*) FROM sqlite_schema");
    if (!tables.ok()) return tables.status();
    if (tables.value() != 0) {
      return Status::FailedPrecondition("job store " + db->path() +
                                        " already holds tables but no hxdem schema version; "
                                        "point hxdemd at a new file or an hxdem job store");
    }
  }
  Status end = snapshot->Commit();
  if (!end.ok()) return end;
  for (int v = static_cast<int>(version.value()) + 1; v <= LatestSchemaVersion(); ++v) {
    Status s = ApplyMigration(db, v);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace hxdem::server
