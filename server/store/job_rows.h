// Row-level reads and writes of the job tables, shared by JobStore's methods.
//
// Every function here runs single statements on a connection the caller holds
// exclusively (JobStore's mutex) and, where several must agree, inside the
// caller's Transaction. None of them takes a lock or begins a transaction.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hxdem/common/status.h"
#include "server/store/job_store.h"

namespace hxdem::server {

class SqliteDb;
class Statement;

// The SELECT list ReadJobColumns expects, in its order; `seq` first.
extern const char* const kJobColumns;
// The same list with '' in place of results_json, for the reads that never
// use the results (JobStore::Fields::kWithoutResults): those are tens of kB
// for a paper-sized job, the rest of the row a few.
extern const char* const kJobColumnsWithoutResults;

// A job row plus its creation-order sequence number (List's page cursor).
struct StoredJob {
  int64_t seq = 0;
  JobRecord job;
};

// Decodes the current row of a statement that selected kJobColumns (labels not
// included). kInternal if the row holds a state name this build does not know.
Result<StoredJob> ReadJobColumns(const Statement& stmt, const std::string& db_path);

// Fills job->labels from job_labels.
Status LoadLabels(SqliteDb* db, JobRecord* job);

// The job with `id` (labels included), or std::nullopt; its results_json
// left empty with JobStore::Fields::kWithoutResults.
Result<std::optional<StoredJob>> FindJob(SqliteDb* db, const std::string& id,
                                         JobStore::Fields fields = JobStore::Fields::kAll);

// Like FindJob, but a missing job is kNotFound with a message naming `id`.
Result<StoredJob> FindJobOrNotFound(SqliteDb* db, const std::string& id,
                                    JobStore::Fields fields = JobStore::Fields::kAll);

// Tries InsertQueuedJob / CreateGroup make at a fresh random id: a 64-bit
// collision twice in a row means a broken RNG.
inline constexpr int kIdAttempts = 4;

// `kind` + "-" + 16 hex digits from the kernel's RNG ('j' jobs, 'g' groups).
// Deliberately no seeded PRNG held in memory: a process that fork()s would
// hand both children the same sequence.
std::string NewRandomId(char kind);

// What Create refuses before touching the database: an empty case, a label
// with an empty key.
Status ValidateNewJob(const JobRecord& job);

// Inserts `job` as QUEUED (case_json, case_hash, labels, priority, request_id
// and owner are read) with its labels and its creation event; its new id.
// REQUIRES: the caller's write transaction; ValidateNewJob passed.
Result<std::string> InsertQueuedJob(SqliteDb* db, const JobRecord& job, int64_t now_ms);

// Appends one row to the job's audit trail. `from` is nullopt for creation.
Status AppendEvent(SqliteDb* db, const std::string& id, int64_t time_ms, std::optional<JobState> from,
                   JobState to, const std::string& note);


}  // namespace hxdem::server
