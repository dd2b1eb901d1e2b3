#include "server/store/job_rows.h"

#include <sys/random.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <utility>

#include "server/store/sqlite_db.h"

namespace hxdem::server {

// One list, two spellings of its 16th column (ReadJobColumns' index 15).
#define HXDEM_JOB_COLUMNS(results_json)                                                              \
  "seq, id, state, case_json, case_hash, priority, request_id, created_ms, started_ms, finished_ms, " \
  "updated_ms, error, cancel_requested, attempts, progress_json, " results_json ", artifact_path, "    \
  "checkpoint_path, owner, heartbeat_ms, interruptions, last_interruption"
const char* const kJobColumns = HXDEM_JOB_COLUMNS("results_json");
const char* const kJobColumnsWithoutResults = HXDEM_JOB_COLUMNS("'' AS results_json");
#undef HXDEM_JOB_COLUMNS

Result<StoredJob> ReadJobColumns(const Statement& stmt, const std::string& db_path) {
  StoredJob row;
  JobRecord& job = row.job;
  row.seq = stmt.ColumnInt(0);
  job.id = stmt.ColumnText(1);
  std::string state = stmt.ColumnText(2);
  std::optional<JobState> parsed = ParseJobState(state);
  if (!parsed) {
    // The CHECK constraint forbids this; only a hand-edited file gets here.
    return Status::Internal("job store " + db_path + ": job " + job.id + " has unknown state \"" + state +
                            "\"; the file was edited by hand or by a newer hxdemd");
  }
  job.state = *parsed;
  job.case_json = stmt.ColumnText(3);
  job.case_hash = stmt.ColumnText(4);
  job.priority = static_cast<int32_t>(stmt.ColumnInt(5));
  job.request_id = stmt.ColumnText(6);  // NULL reads as ""
  job.created_ms = stmt.ColumnInt(7);
  job.started_ms = stmt.ColumnInt(8);
  job.finished_ms = stmt.ColumnInt(9);
  job.updated_ms = stmt.ColumnInt(10);
  job.error = stmt.ColumnText(11);
  job.cancel_requested = stmt.ColumnInt(12) != 0;
  job.attempts = static_cast<int32_t>(stmt.ColumnInt(13));
  job.progress_json = stmt.ColumnText(14);
  job.results_json = stmt.ColumnText(15);
  job.artifact_path = stmt.ColumnText(16);
  job.checkpoint_path = stmt.ColumnText(17);
  job.owner = stmt.ColumnText(18);
  job.heartbeat_ms = stmt.ColumnInt(19);
  job.interruptions = static_cast<int32_t>(stmt.ColumnInt(20));
  job.last_interruption = stmt.ColumnText(21);
  return row;
}

Status LoadLabels(SqliteDb* db, JobRecord* job) {
  Result<Statement> stmt = db->PrepareCached("SELECT key, value FROM job_labels WHERE job_id = ?");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, job->id);
  job->labels.clear();
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return Status::Ok();
    job->labels.emplace(stmt->ColumnText(0), stmt->ColumnText(1));
  }
}

Result<std::optional<StoredJob>> FindJob(SqliteDb* db, const std::string& id, JobStore::Fields fields) {
  static const std::string kSql = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?";
  static const std::string kSqlWithoutResults =
      std::string("SELECT ") + kJobColumnsWithoutResults + " FROM jobs WHERE id = ?";
  Result<Statement> stmt = db->PrepareCached(fields == JobStore::Fields::kAll ? kSql : kSqlWithoutResults);
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id);
  Result<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<StoredJob>();
  Result<StoredJob> job = ReadJobColumns(stmt.value(), db->path());
  if (!job.ok()) return job.status();
  Status s = LoadLabels(db, &job->job);
  if (!s.ok()) return s;
  return std::optional<StoredJob>(std::move(job).value());
}

Result<StoredJob> FindJobOrNotFound(SqliteDb* db, const std::string& id, JobStore::Fields fields) {
  Result<std::optional<StoredJob>> found = FindJob(db, id, fields);
  if (!found.ok()) return found.status();
  if (!found.value()) return JobNotFound(id);
  return std::move(*found.value());
}

Status AppendEvent(SqliteDb* db, const std::string& id, int64_t time_ms, std::optional<JobState> from,
                   JobState to, const std::string& note) {
  Result<Statement> stmt = db->PrepareCached(
      "INSERT INTO job_events (job_id, time_ms, from_state, to_state, note) VALUES (?, ?, ?, ?, ?)");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id).Bind(2, time_ms);
  if (from) {
    stmt->Bind(3, JobStateName(*from));
  } else {
    stmt->BindNull(3);
  }
  stmt->Bind(4, JobStateName(to)).Bind(5, note);
  return stmt->Run();
}

std::string NewRandomId(char kind) {
  uint64_t bits = 0;
  if (getrandom(&bits, sizeof(bits), 0) != static_cast<ssize_t>(sizeof(bits))) {
    // getrandom cannot fail on Linux >= 3.17 once the pool is seeded; this
    // fallback only keeps ids distinct, and the UNIQUE constraint catches the rest.
    static uint64_t counter = 0;
    bits = static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
           (static_cast<uint64_t>(getpid()) << 48) ^ (++counter * 0x9e3779b97f4a7c15ULL);
  }
  char id[19];
  std::snprintf(id, sizeof(id), "%c-%016llx", kind, static_cast<unsigned long long>(bits));
  return id;
}

Status ValidateNewJob(const JobRecord& job) {
  if (job.case_json.empty()) {
    return Status::InvalidArgument("job case_json is empty; pass the case definition as JSON");
  }
  for (const auto& [key, value] : job.labels) {
    if (key.empty()) {
      return Status::InvalidArgument("job label with value \"" + value +
                                     "\" has an empty key; give every label a non-empty key");
    }
  }
  return Status::Ok();
}

Result<std::string> InsertQueuedJob(SqliteDb* db, const JobRecord& job, int64_t now_ms) {
  Result<Statement> insert = db->PrepareCached(
      "INSERT INTO jobs (id, state, case_json, case_hash, priority, request_id, created_ms, updated_ms, owner) "
      "VALUES (?, 'QUEUED', ?, ?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  std::string id;
  for (int attempt = 0;; ++attempt) {
    id = NewRandomId('j');
    insert->Reset();
    insert->Bind(1, id).Bind(2, job.case_json).Bind(3, job.case_hash).Bind(4, int64_t{job.priority});
    if (job.request_id.empty()) {
      insert->BindNull(5);
    } else {
      insert->Bind(5, job.request_id);
    }
    insert->Bind(6, now_ms).Bind(7, now_ms).Bind(8, job.owner);
    Status s = insert->Run();
    if (s.ok()) break;
    // Only an id collision is worth another try; the failed statement alone was
    // rolled back, the transaction is still open.
    if (!db->last_error_is_unique_violation() || attempt + 1 == kIdAttempts) return s;
  }

  Result<Statement> label = db->PrepareCached("INSERT INTO job_labels (job_id, key, value) VALUES (?, ?, ?)");
  if (!label.ok()) return label.status();
  for (const auto& [key, value] : job.labels) {
    label->Reset();
    label->Bind(1, id).Bind(2, key).Bind(3, value);
    Status s = label->Run();
    if (!s.ok()) return s;
  }
  Status s = AppendEvent(db, id, now_ms, std::nullopt, JobState::kQueued, "created");
  if (!s.ok()) return s;
  return id;
}

Status JobNotFound(const std::string& id) {
  return Status::NotFound("no job with id \"" + id +
                          "\"; job ids look like j-0123456789abcdef and come from SubmitJob or ListJobs");
}

}  // namespace hxdem::server
