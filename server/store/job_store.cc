#include "server/store/job_store.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "server/store/job_rows.h"
#include "server/store/page_token.h"
#include "server/store/schema.h"
#include "server/store/sqlite_db.h"

namespace hxdem::server {
namespace {

// Whether `stored` (an existing job with the same request_id) holds the same
// case as `job`: by hash when both carry one, else by the JSON text.
bool SameCase(const JobRecord& stored, const JobRecord& job) {
  if (!stored.case_hash.empty() && !job.case_hash.empty()) return stored.case_hash == job.case_hash;
  return stored.case_json == job.case_json;
}

// The job submitted with `request_id`, if any. REQUIRES: request_id non-empty;
// the caller holds the store's mutex (and a transaction where it matters).
Result<std::optional<StoredJob>> FindJobByRequestId(SqliteDb* db, const std::string& request_id) {
  Result<Statement> find = db->PrepareCached("SELECT id FROM jobs WHERE request_id = ?");
  if (!find.ok()) return find.status();
  find->Bind(1, request_id);
  Result<bool> row = find->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<StoredJob>();
  return FindJob(db, find->ColumnText(0));
}

// Updates `id` in one statement guarded by `state_condition`; when no row
// matched, explains why: the job does not exist, or it is in the wrong state.
// `also`: more assignments for the same UPDATE ("" or "x = 0, ").
Status UpdateRunningJob(SqliteDb* db, const std::string& id, const char* column, const std::string& value,
                        int64_t now_ms, const char* what, const char* also = "") {
  // Any write about a running job is a sign of life: it refreshes the heartbeat.
  Result<Statement> stmt = db->PrepareCached(std::string("UPDATE jobs SET ") + also + column +
                                       " = ?, updated_ms = ?, heartbeat_ms = ? WHERE id = ? AND "
                                       "state = 'RUNNING'");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, value).Bind(2, now_ms).Bind(3, now_ms).Bind(4, id);
  Status s = stmt->Run();
  if (!s.ok()) return s;
  if (db->changes() == 1) return Status::Ok();
  Result<StoredJob> job = FindJobOrNotFound(db, id);
  if (!job.ok()) return job.status();
  return Status::FailedPrecondition(std::string("cannot save the ") + what + " of job " + id + ": it is " +
                                    JobStateName(job->job.state) + ", and only a RUNNING job takes one");
}

}  // namespace

const char* JobStateName(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "QUEUED";
    case JobState::kRunning:
      return "RUNNING";
    case JobState::kSucceeded:
      return "SUCCEEDED";
    case JobState::kFailed:
      return "FAILED";
    case JobState::kCancelled:
      return "CANCELLED";
  }
  return "UNKNOWN";
}

std::optional<JobState> ParseJobState(const std::string& name) {
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    if (name == JobStateName(s)) return s;
  }
  return std::nullopt;
}

bool IsTerminal(JobState state) {
  return state == JobState::kSucceeded || state == JobState::kFailed || state == JobState::kCancelled;
}

int JobStore::SchemaVersion() { return LatestSchemaVersion(); }

JobStore::JobStore(std::unique_ptr<SqliteDb> db, JobStoreOptions options)
    : db_(std::move(db)), options_(std::move(options)) {}

JobStore::~JobStore() = default;

int64_t JobStore::Now() const {
  if (options_.now_ms) return options_.now_ms();
  using std::chrono::duration_cast;
  using std::chrono::milliseconds;
  return duration_cast<milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Result<std::unique_ptr<JobStore>> JobStore::Open(const std::string& path, JobStoreOptions options) {
  if (path.empty()) {
    return Status::InvalidArgument("job store path is empty; give a database file path (or \":memory:\")");
  }
  if (options.busy_timeout_ms < 0) {
    return Status::InvalidArgument("job store busy_timeout_ms is " + std::to_string(options.busy_timeout_ms) +
                                   "; use 0 (fail at once) or a positive wait in milliseconds");
  }
  Result<std::unique_ptr<SqliteDb>> opened = SqliteDb::Open(path, options.vfs);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<SqliteDb> db = std::move(opened).value();

  // The busy timeout first: switching to WAL and migrating wait on other processes.
  Status s = db->Exec("PRAGMA busy_timeout = " + std::to_string(options.busy_timeout_ms));
  if (s.ok()) s = db->Exec("PRAGMA foreign_keys = ON");
  if (!s.ok()) return s;
  std::string mode;
  {  // scoped: an unfinished statement would block the migrations' COMMIT
    Result<Statement> wal = db->Prepare("PRAGMA journal_mode = WAL");
    if (!wal.ok()) return wal.status();
    Result<bool> row = wal->Step();
    if (!row.ok()) return row.status();
    if (row.value()) mode = wal->ColumnText(0);
  }
  // An in-memory database reports "memory"; a file that cannot do WAL (e.g. on
  // some network filesystems) keeps its old mode, and then claims across
  // processes would block readers: refuse rather than run degraded.
  if (mode != "wal" && mode != "memory") {
    return Status::FailedPrecondition("job store " + path + " could not switch to WAL journal mode (got \"" +
                                      mode + "\"); put the database on a local filesystem");
  }
  // WAL + NORMAL survives process crashes; FULL also survives power loss.
  s = db->Exec(options.fsync_every_commit ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL");
  if (s.ok()) s = MigrateToLatest(db.get());
  if (!s.ok()) return s;
  return std::unique_ptr<JobStore>(new JobStore(std::move(db), std::move(options)));
}

Status RequestIdReused(const std::string& request_id, const std::string& job_id) {
  return Status::AlreadyExists("request_id \"" + request_id + "\" was already used for a different case (job " +
                               job_id + "); use a new request_id for a new case");
}

Result<JobRecord> JobStore::Create(JobRecord job, bool* created) {
  if (created != nullptr) *created = false;
  const std::string request_id = job.request_id;
  std::vector<JobRecord> one;
  one.push_back(std::move(job));
  Result<NewJobOutcome> outcome = std::move(CreateBatch(std::move(one)).front());
  if (!outcome.ok()) return outcome.status();
  if (outcome->kind == NewJobOutcome::Kind::kExisting) {
    if (!outcome->same_case) return RequestIdReused(request_id, outcome->job.id);
    return std::move(outcome->job);  // an idempotent retry; nothing written
  }
  if (created != nullptr) *created = true;
  return std::move(outcome->job);
}

std::vector<Result<NewJobOutcome>> JobStore::CreateBatch(std::vector<JobRecord> jobs, int64_t max_queued) {
  std::vector<Result<NewJobOutcome>> out;
  out.reserve(jobs.size());
  const auto all_failed = [&jobs](const Status& s) {
    return std::vector<Result<NewJobOutcome>>(jobs.size(), Result<NewJobOutcome>(s));
  };

  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return all_failed(txn.status());
  const int64_t now = Now();
  std::optional<int64_t> queued;  // counted once, when a new job first needs it
  for (JobRecord& job : jobs) {
    if (Status valid = ValidateNewJob(job); !valid.ok()) {
      out.emplace_back(valid);
      continue;
    }
    if (!job.request_id.empty()) {
      Result<std::optional<StoredJob>> existing = FindJobByRequestId(db, job.request_id);
      if (!existing.ok()) return all_failed(existing.status());
      if (existing->has_value()) {
        NewJobOutcome o{NewJobOutcome::Kind::kExisting, std::move(existing.value()->job)};
        o.same_case = SameCase(o.job, job);
        out.emplace_back(std::move(o));
        continue;
      }
    }
    if (!queued) {
      Result<int64_t> n = db->QueryInt("SELECT COUNT(*) FROM jobs WHERE state = 'QUEUED'");
      if (!n.ok()) return all_failed(n.status());
      queued = n.value();
    }
    if (*queued >= max_queued) {
      NewJobOutcome o;
      o.kind = NewJobOutcome::Kind::kQueueFull;
      o.queued = *queued;
      out.emplace_back(std::move(o));
      continue;
    }
    Result<std::string> id = InsertQueuedJob(db, job, now);
    if (!id.ok()) return all_failed(id.status());  // the transaction rolls back: nothing written
    ++*queued;
    // The row as inserted, without reading it back: every column the INSERT
    // leaves out has the schema's default, which is JobRecord's.
    JobRecord stored;
    stored.id = std::move(id).value();
    stored.state = JobState::kQueued;
    stored.case_json = std::move(job.case_json);
    stored.case_hash = std::move(job.case_hash);
    stored.labels = std::move(job.labels);
    stored.priority = job.priority;
    stored.request_id = std::move(job.request_id);
    stored.owner = std::move(job.owner);
    stored.created_ms = stored.updated_ms = now;
    out.emplace_back(NewJobOutcome{NewJobOutcome::Kind::kCreated, std::move(stored)});
  }
  Status s = txn->Commit();
  if (!s.ok()) return all_failed(s);
  return out;
}

Result<JobRecord> JobStore::Get(const std::string& id, Fields fields) {
  std::lock_guard<std::mutex> lock(mu_);
  Result<Transaction> txn = Transaction::Begin(db_.get(), Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<StoredJob> job = FindJobOrNotFound(db_.get(), id, fields);
  if (!job.ok()) return job.status();
  return std::move(job->job);
}

Result<std::optional<JobRecord>> JobStore::FindByRequestId(const std::string& request_id) {
  if (request_id.empty()) return std::optional<JobRecord>();
  std::lock_guard<std::mutex> lock(mu_);
  Result<Transaction> txn = Transaction::Begin(db_.get(), Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<std::optional<StoredJob>> found = FindJobByRequestId(db_.get(), request_id);
  if (!found.ok()) return found.status();
  if (!found->has_value()) return std::optional<JobRecord>();
  return std::optional<JobRecord>(std::move(found.value()->job));
}

Result<ListPage> JobStore::List(const ListFilter& filter, Fields fields) {
  const uint64_t fingerprint = FilterFingerprint(filter);
  Result<PageRequest> request = ResolvePageRequest(filter.page_size, filter.page_token, fingerprint);
  if (!request.ok()) return request.status();
  const int32_t page_size = request.value().page_size;
  const std::optional<PageCursor>& after = request.value().after;

  std::string sql = std::string("SELECT ") + (fields == Fields::kAll ? kJobColumns : kJobColumnsWithoutResults) +
                    " FROM jobs j WHERE 1";
  if (filter.state) sql += " AND j.state = ?";
  if (filter.owner) sql += " AND j.owner = ?";
  for (size_t i = 0; i < filter.labels.size(); ++i) {
    sql += " AND EXISTS (SELECT 1 FROM job_labels l WHERE l.job_id = j.id AND l.key = ? AND l.value = ?)";
  }
  if (after) sql += " AND (j.created_ms < ? OR (j.created_ms = ? AND j.seq < ?))";
  // One row more than the page: its presence says whether another page exists.
  sql += " ORDER BY j.created_ms DESC, j.seq DESC LIMIT ?";

  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<Statement> stmt = db->Prepare(sql);
  if (!stmt.ok()) return stmt.status();
  int index = 1;
  if (filter.state) stmt->Bind(index++, JobStateName(*filter.state));
  if (filter.owner) stmt->Bind(index++, *filter.owner);
  for (const auto& [key, value] : filter.labels) {
    stmt->Bind(index, key).Bind(index + 1, value);
    index += 2;
  }
  if (after) {
    stmt->Bind(index, after->created_ms).Bind(index + 1, after->created_ms).Bind(index + 2, after->seq);
    index += 3;
  }
  stmt->Bind(index, int64_t{page_size} + 1);

  ListPage page;
  PageCursor last;
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    if (static_cast<int32_t>(page.jobs.size()) == page_size) {
      page.next_page_token = EncodePageToken(last, fingerprint);
      break;
    }
    Result<StoredJob> job = ReadJobColumns(stmt.value(), db->path());
    if (!job.ok()) return job.status();
    last = PageCursor{job->job.created_ms, job->seq};
    page.jobs.push_back(std::move(job->job));
  }
  for (JobRecord& job : page.jobs) {
    Status s = LoadLabels(db, &job);
    if (!s.ok()) return s;
  }
  return page;
}

Result<std::optional<JobRecord>> JobStore::ClaimNext() {
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  // The write lock is taken before the SELECT, so no other thread or process can
  // pick the same row between our SELECT and UPDATE.
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  Result<Statement> next = db->PrepareCached(
      "SELECT id, attempts FROM jobs WHERE state = 'QUEUED' AND cancel_requested = 0 "
      "ORDER BY priority DESC, created_ms, seq LIMIT 1");
  if (!next.ok()) return next.status();
  Result<bool> row = next->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<JobRecord>();  // rolls back an empty transaction
  const std::string id = next->ColumnText(0);
  const int64_t attempt = next->ColumnInt(1) + 1;
  next->Reset();  // done reading: release the cursor before the UPDATE

  const int64_t now = Now();
  Result<Statement> claim = db->PrepareCached(
      "UPDATE jobs SET state = 'RUNNING', started_ms = ?, updated_ms = ?, heartbeat_ms = ?, "
      "attempts = attempts + 1 WHERE id = ?");
  if (!claim.ok()) return claim.status();
  claim->Bind(1, now).Bind(2, now).Bind(3, now).Bind(4, id);
  Status s = claim->Run();
  if (s.ok()) {
    s = AppendEvent(db, id, now, JobState::kQueued, JobState::kRunning,
                    "claimed (attempt " + std::to_string(attempt) + ")");
  }
  if (!s.ok()) return s;
  Result<StoredJob> job = FindJobOrNotFound(db, id);
  if (!job.ok()) return job.status();
  s = txn->Commit();
  if (!s.ok()) return s;
  return std::optional<JobRecord>(std::move(job->job));
}

Status JobStore::SaveProgress(const std::string& id, const std::string& progress_json) {
  std::lock_guard<std::mutex> lock(mu_);
  return UpdateRunningJob(db_.get(), id, "progress_json", progress_json, Now(), "progress");
}

Status JobStore::Heartbeat(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t now = Now();
  Result<Statement> beat =
      db_->PrepareCached("UPDATE jobs SET heartbeat_ms = ? WHERE id = ? AND state = 'RUNNING'");
  if (!beat.ok()) return beat.status();
  beat->Bind(1, now).Bind(2, id);
  return beat->Run();
}

Status JobStore::SaveCheckpoint(const std::string& id, const std::string& path) {
  std::lock_guard<std::mutex> lock(mu_);
  // A checkpoint is progress: the interruptions before it no longer count
  // towards the cap (RecoverCrashed), so a long job that survives crashes
  // by resuming is never failed for them.
  return UpdateRunningJob(db_.get(), id, "checkpoint_path", path, Now(), "checkpoint",
                          "interruptions = 0, ");
}

Status JobStore::Finish(const std::string& id, JobState terminal, const std::string& error,
                        const std::string& results_json, const std::string& artifact_path) {
  if (!IsTerminal(terminal)) {
    return Status::InvalidArgument(std::string("Finish(") + id + ") was given state " +
                                   JobStateName(terminal) + "; pass SUCCEEDED, FAILED or CANCELLED");
  }
  // A FAILED job without a reason is a caller bug, but refusing to record it
  // would leave the job RUNNING until the next restart runs it again: record the
  // failure and say whose bug it is instead.
  const std::string reason = terminal == JobState::kFailed && error.empty()
                                 ? "the job failed without a reason; report this as an hxdemd bug"
                                 : error;
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  Result<StoredJob> job = FindJobOrNotFound(db, id);
  if (!job.ok()) return job.status();
  const JobState from = job->job.state;
  const bool allowed =
      from == JobState::kRunning || (from == JobState::kQueued && terminal == JobState::kCancelled);
  if (!allowed) {
    return Status::FailedPrecondition("cannot finish job " + id + " as " + JobStateName(terminal) +
                                      ": it is " + JobStateName(from) +
                                      "; only a RUNNING job finishes (a QUEUED one "
                                      "may only be CANCELLED)");
  }
  const int64_t now = Now();
  Result<Statement> update = db->PrepareCached(
      "UPDATE jobs SET state = ?, finished_ms = ?, updated_ms = ?, error = ?, results_json = ?, "
      "artifact_path = ? WHERE id = ?");
  if (!update.ok()) return update.status();
  update->Bind(1, JobStateName(terminal)).Bind(2, now).Bind(3, now).Bind(4, reason);
  update->Bind(5, results_json).Bind(6, artifact_path).Bind(7, id);
  Status s = update->Run();
  if (s.ok()) s = AppendEvent(db, id, now, from, terminal, reason.empty() ? "finished" : reason);
  if (!s.ok()) return s;
  return txn->Commit();
}

Result<JobRecord> JobStore::RequestCancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  Result<StoredJob> job = FindJobOrNotFound(db, id);
  if (!job.ok()) return job.status();
  const JobState state = job->job.state;
  if (IsTerminal(state) || (state == JobState::kRunning && job->job.cancel_requested)) {
    return std::move(job->job);  // nothing left to do
  }
  const int64_t now = Now();
  Status s;
  if (state == JobState::kQueued) {
    Result<Statement> cancel =
        db->PrepareCached("UPDATE jobs SET state = 'CANCELLED', finished_ms = ?, updated_ms = ? WHERE id = ?");
    if (!cancel.ok()) return cancel.status();
    cancel->Bind(1, now).Bind(2, now).Bind(3, id);
    s = cancel->Run();
    if (s.ok()) s = AppendEvent(db, id, now, state, JobState::kCancelled, "cancelled before it started");
  } else {  // RUNNING: the worker notices the flag and finishes the job itself.
    Result<Statement> flag = db->PrepareCached("UPDATE jobs SET cancel_requested = 1, updated_ms = ? WHERE id = ?");
    if (!flag.ok()) return flag.status();
    flag->Bind(1, now).Bind(2, id);
    s = flag->Run();
    if (s.ok()) s = AppendEvent(db, id, now, state, state, "cancel requested");
  }
  if (!s.ok()) return s;
  Result<StoredJob> updated = FindJobOrNotFound(db, id);
  if (!updated.ok()) return updated.status();
  s = txn->Commit();
  if (!s.ok()) return s;
  return std::move(updated->job);
}

Result<std::vector<std::string>> JobStore::RequeueInterrupted() {
  Result<Recovery> done = Requeue(/*count_crash=*/false, 0);
  if (!done.ok()) return done.status();
  return std::move(done->requeued);
}

Result<Recovery> JobStore::RecoverCrashed(int max_interruptions) {
  return Requeue(/*count_crash=*/true, max_interruptions);
}

Result<Recovery> JobStore::Requeue(bool count_crash, int max_interruptions) {
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  Result<Statement> running = db->PrepareCached(
      "SELECT id, cancel_requested, attempts, interruptions, heartbeat_ms FROM jobs "
      "WHERE state = 'RUNNING' ORDER BY seq");
  if (!running.ok()) return running.status();
  struct Interrupted {
    std::string id;
    bool cancel_requested;
    int64_t attempts, interruptions, heartbeat_ms;
  };
  std::vector<Interrupted> jobs;
  for (;;) {
    Result<bool> row = running->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    jobs.push_back({running->ColumnText(0), running->ColumnInt(1) != 0, running->ColumnInt(2),
                    running->ColumnInt(3), running->ColumnInt(4)});
  }
  running->Reset();

  const int64_t now = Now();
  // started_ms goes back to 0: a QUEUED job has not started; the claim history
  // stays in job_events. progress_json and checkpoint_path are kept for the resume.
  Result<Statement> requeue = db->PrepareCached(
      "UPDATE jobs SET state = 'QUEUED', started_ms = 0, updated_ms = ?, interruptions = ?, "
      "last_interruption = ? WHERE id = ?");
  Result<Statement> end = db->PrepareCached(
      "UPDATE jobs SET state = ?, finished_ms = ?, updated_ms = ?, error = ?, interruptions = ?, "
      "last_interruption = ? WHERE id = ?");
  if (!requeue.ok()) return requeue.status();
  if (!end.ok()) return end.status();
  Recovery recovery;
  for (const Interrupted& job : jobs) {
    const int64_t count = job.interruptions + (count_crash ? 1 : 0);
    std::string what = "the server stopped during attempt " + std::to_string(job.attempts);
    if (count_crash) {
      what = "the server died during attempt " + std::to_string(job.attempts) +
             (job.heartbeat_ms > 0 ? ", " + std::to_string((now - job.heartbeat_ms) / 1000) +
                                         " s after the job's last heartbeat"
                                   : "");
    }
    Status s;
    JobState to = JobState::kQueued;
    std::string error;
    if (job.cancel_requested) {
      to = JobState::kCancelled;  // the user asked to stop it; running it again would ignore them
      error = "server stopped after cancel was requested";
    } else if (count_crash && max_interruptions > 0 && count >= max_interruptions) {
      to = JobState::kFailed;
      error = "interrupted " + std::to_string(count) + " times (last: " + what +
              "); not run again, so a job that brings the server down cannot crash-loop it. "
              "Check the server log and the case's memory estimate, then submit it again";
    }
    if (to == JobState::kQueued) {
      requeue->Reset();
      requeue->Bind(1, now).Bind(2, count).Bind(3, count_crash ? what : std::string()).Bind(4, job.id);
      s = requeue->Run();
      if (s.ok()) s = AppendEvent(db, job.id, now, JobState::kRunning, JobState::kQueued, "requeued: " + what);
      recovery.requeued.push_back(job.id);
    } else {
      end->Reset();
      end->Bind(1, JobStateName(to)).Bind(2, now).Bind(3, now).Bind(4, error).Bind(5, count);
      end->Bind(6, count_crash ? what : std::string()).Bind(7, job.id);
      s = end->Run();
      if (s.ok()) s = AppendEvent(db, job.id, now, JobState::kRunning, to, error);
      (to == JobState::kFailed ? recovery.failed : recovery.cancelled).push_back(job.id);
    }
    if (!s.ok()) return s;
  }
  Status s = txn->Commit();
  if (!s.ok()) return s;
  return recovery;
}

Result<JobRecord> JobStore::Delete(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  Result<StoredJob> job = FindJobOrNotFound(db, id);
  if (!job.ok()) return job.status();
  if (!IsTerminal(job->job.state)) {
    return Status::FailedPrecondition("job " + id + " is " + JobStateName(job->job.state) +
                                      ": only a finished job can be deleted; cancel it first");
  }
  Result<Statement> del = db->PrepareCached("DELETE FROM jobs WHERE id = ?");  // labels, events cascade
  if (!del.ok()) return del.status();
  del->Bind(1, id);
  Status s = del->Run();
  if (s.ok()) s = txn->Commit();
  if (!s.ok()) return s;
  return std::move(job->job);
}

Result<std::vector<std::string>> JobStore::FinishedBefore(int64_t cutoff_ms, int limit) {
  std::lock_guard<std::mutex> lock(mu_);
  Result<Statement> stmt = db_->PrepareCached(
      "SELECT id FROM jobs WHERE finished_ms > 0 AND finished_ms < ? AND "
      "state IN ('SUCCEEDED','FAILED','CANCELLED') ORDER BY finished_ms LIMIT ?");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, cutoff_ms).Bind(2, int64_t{limit});
  std::vector<std::string> ids;
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return ids;
    ids.push_back(stmt->ColumnText(0));
  }
}

Result<std::map<JobState, int64_t>> JobStore::CountByState() {
  std::lock_guard<std::mutex> lock(mu_);
  std::map<JobState, int64_t> counts;
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    counts[s] = 0;
  }
  Result<Statement> stmt = db_->PrepareCached("SELECT state, COUNT(*) FROM jobs GROUP BY state");
  if (!stmt.ok()) return stmt.status();
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return counts;
    if (std::optional<JobState> state = ParseJobState(stmt->ColumnText(0))) {
      counts[*state] = stmt->ColumnInt(1);
    }
  }
}

Result<int64_t> JobStore::CountQueued() {
  std::lock_guard<std::mutex> lock(mu_);
  return db_->QueryInt("SELECT COUNT(*) FROM jobs WHERE state = 'QUEUED'");
}

Result<std::vector<JobEvent>> JobStore::Events(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<std::optional<StoredJob>> job = FindJob(db, id);
  if (!job.ok()) return job.status();
  if (!job.value()) return JobNotFound(id);
  Result<Statement> stmt =
      db->PrepareCached("SELECT time_ms, from_state, to_state, note FROM job_events WHERE job_id = ? ORDER BY seq");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, id);
  std::vector<JobEvent> events;
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return events;
    JobEvent e;
    e.time_ms = stmt->ColumnInt(0);
    if (!stmt->ColumnIsNull(1)) e.from = ParseJobState(stmt->ColumnText(1));
    e.to = ParseJobState(stmt->ColumnText(2)).value_or(JobState::kQueued);
    e.note = stmt->ColumnText(3);
    events.push_back(std::move(e));
  }
}

}  // namespace hxdem::server
