// JobStore's groups (sweeps): a group row, its member rows and the member
// jobs, written together in one transaction.
#include <algorithm>
#include <utility>

#include "server/store/job_rows.h"
#include "server/store/job_store.h"
#include "server/store/page_token.h"
#include "server/store/sqlite_db.h"

namespace hxdem::server {
namespace {

constexpr const char* kGroupColumns = "seq, id, request_id, owner, spec_json, spec_hash, created_ms";

struct StoredGroup {
  int64_t seq = 0;
  GroupRecord group;
};

StoredGroup ReadGroupColumns(const Statement& stmt) {
  StoredGroup row;
  row.seq = stmt.ColumnInt(0);
  row.group.id = stmt.ColumnText(1);
  row.group.request_id = stmt.ColumnText(2);  // NULL reads as ""
  row.group.owner = stmt.ColumnText(3);
  row.group.spec_json = stmt.ColumnText(4);
  row.group.spec_hash = stmt.ColumnText(5);
  row.group.created_ms = stmt.ColumnInt(6);
  return row;
}

Status LoadMembers(SqliteDb* db, GroupRecord* group) {
  Result<Statement> stmt =
      db->PrepareCached("SELECT job_id, values_json FROM job_group_members WHERE group_id = ? ORDER BY position");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, group->id);
  group->members.clear();
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) return Status::Ok();
    group->members.push_back({stmt->ColumnText(0), stmt->ColumnText(1)});
  }
}

// The group whose `column` ("id" or "request_id") is `value`, members included.
Result<std::optional<GroupRecord>> FindGroupBy(SqliteDb* db, const char* column, const std::string& value) {
  Result<Statement> stmt =
      db->PrepareCached(std::string("SELECT ") + kGroupColumns + " FROM job_groups WHERE " + column + " = ?");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, value);
  Result<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<GroupRecord>();
  GroupRecord group = ReadGroupColumns(stmt.value()).group;
  Status s = LoadMembers(db, &group);
  if (!s.ok()) return s;
  return std::optional<GroupRecord>(std::move(group));
}

}  // namespace

Status GroupNotFound(const std::string& id) {
  return Status::NotFound("no group with id \"" + id +
                          "\"; group ids look like g-0123456789abcdef and come from SubmitSweep or ListGroups");
}

Result<GroupRecord> JobStore::CreateGroup(GroupRecord group, const std::vector<JobRecord>& jobs,
                                          const std::vector<std::string>& member_values_json, bool* created) {
  if (created != nullptr) *created = false;
  if (jobs.empty()) return Status::InvalidArgument("a group needs at least one job");
  if (member_values_json.size() != jobs.size()) {
    return Status::InvalidArgument("CreateGroup was given " + std::to_string(jobs.size()) + " jobs but " +
                                   std::to_string(member_values_json.size()) + " member values");
  }
  for (const JobRecord& job : jobs) {
    Status valid = ValidateNewJob(job);
    if (!valid.ok()) return valid;
  }

  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kWrite);
  if (!txn.ok()) return txn.status();
  if (!group.request_id.empty()) {
    Result<std::optional<GroupRecord>> existing = FindGroupBy(db, "request_id", group.request_id);
    if (!existing.ok()) return existing.status();
    if (existing->has_value()) {
      if (existing.value()->spec_hash != group.spec_hash) {
        return Status::AlreadyExists("request_id \"" + group.request_id +
                                     "\" was already used for a different sweep (group " + existing.value()->id +
                                     "); use a new request_id for a new sweep");
      }
      return std::move(*existing.value());  // an idempotent retry; nothing written
    }
  }

  const int64_t now = Now();
  Result<Statement> insert = db->PrepareCached(
      "INSERT INTO job_groups (id, request_id, owner, spec_json, spec_hash, created_ms) VALUES (?, ?, ?, ?, ?, ?)");
  if (!insert.ok()) return insert.status();
  for (int attempt = 0;; ++attempt) {
    group.id = NewRandomId('g');
    insert->Reset();
    insert->Bind(1, group.id);
    if (group.request_id.empty()) {
      insert->BindNull(2);
    } else {
      insert->Bind(2, group.request_id);
    }
    insert->Bind(3, group.owner).Bind(4, group.spec_json).Bind(5, group.spec_hash).Bind(6, now);
    Status s = insert->Run();
    if (s.ok()) break;
    if (!db->last_error_is_unique_violation() || attempt + 1 == kIdAttempts) return s;
  }

  Result<Statement> member = db->PrepareCached(
      "INSERT INTO job_group_members (group_id, position, job_id, values_json) VALUES (?, ?, ?, ?)");
  if (!member.ok()) return member.status();
  group.members.clear();
  for (size_t i = 0; i < jobs.size(); ++i) {
    Result<std::string> id = InsertQueuedJob(db, jobs[i], now);
    if (!id.ok()) return id.status();  // the transaction rolls back: no group, no job
    member->Reset();
    member->Bind(1, group.id).Bind(2, static_cast<int64_t>(i)).Bind(3, id.value()).Bind(4, member_values_json[i]);
    Status s = member->Run();
    if (!s.ok()) return s;
    group.members.push_back({id.value(), member_values_json[i]});
  }
  Status s = txn->Commit();
  if (!s.ok()) return s;
  group.created_ms = now;
  if (created != nullptr) *created = true;
  return group;
}

Result<GroupRecord> JobStore::GetGroup(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  Result<Transaction> txn = Transaction::Begin(db_.get(), Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<std::optional<GroupRecord>> found = FindGroupBy(db_.get(), "id", id);
  if (!found.ok()) return found.status();
  if (!found->has_value()) return GroupNotFound(id);
  return std::move(*found.value());
}

Result<std::optional<GroupRecord>> JobStore::FindGroupByRequestId(const std::string& request_id) {
  if (request_id.empty()) return std::optional<GroupRecord>();
  std::lock_guard<std::mutex> lock(mu_);
  Result<Transaction> txn = Transaction::Begin(db_.get(), Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  return FindGroupBy(db_.get(), "request_id", request_id);
}

Result<std::optional<JobGroupMembership>> JobStore::GroupOfJob(const std::string& job_id) {
  std::lock_guard<std::mutex> lock(mu_);
  // job_group_members_by_job; a job is a member of one group at most.
  Result<Statement> stmt = db_->PrepareCached("SELECT group_id, values_json FROM job_group_members WHERE job_id = ?");
  if (!stmt.ok()) return stmt.status();
  stmt->Bind(1, job_id);
  Result<bool> row = stmt->Step();
  if (!row.ok()) return row.status();
  if (!row.value()) return std::optional<JobGroupMembership>();
  return std::optional<JobGroupMembership>(JobGroupMembership{stmt->ColumnText(0), stmt->ColumnText(1)});
}

Result<GroupPage> JobStore::ListGroups(const GroupListFilter& filter) {
  const uint64_t fingerprint = FilterFingerprint(filter);
  Result<PageRequest> request = ResolvePageRequest(filter.page_size, filter.page_token, fingerprint);
  if (!request.ok()) return request.status();
  const int32_t page_size = request.value().page_size;
  const std::optional<PageCursor>& after = request.value().after;
  std::string sql = std::string("SELECT ") + kGroupColumns + " FROM job_groups WHERE 1";
  if (filter.owner) sql += " AND owner = ?";
  if (after) sql += " AND (created_ms < ? OR (created_ms = ? AND seq < ?))";
  sql += " ORDER BY created_ms DESC, seq DESC LIMIT ?";

  std::lock_guard<std::mutex> lock(mu_);
  SqliteDb* db = db_.get();
  Result<Transaction> txn = Transaction::Begin(db, Transaction::Kind::kRead);
  if (!txn.ok()) return txn.status();
  Result<Statement> stmt = db->Prepare(sql);
  if (!stmt.ok()) return stmt.status();
  int index = 1;
  if (filter.owner) stmt->Bind(index++, *filter.owner);
  if (after) {
    stmt->Bind(index, after->created_ms).Bind(index + 1, after->created_ms).Bind(index + 2, after->seq);
    index += 3;
  }
  stmt->Bind(index, int64_t{page_size} + 1);  // one more: is there another page?
  GroupPage page;
  PageCursor last;
  for (;;) {
    Result<bool> row = stmt->Step();
    if (!row.ok()) return row.status();
    if (!row.value()) break;
    if (static_cast<int32_t>(page.groups.size()) == page_size) {
      page.next_page_token = EncodePageToken(last, fingerprint);
      break;
    }
    StoredGroup g = ReadGroupColumns(stmt.value());
    last = PageCursor{g.group.created_ms, g.seq};
    page.groups.push_back(std::move(g.group));
  }
  for (GroupRecord& g : page.groups) {
    Status s = LoadMembers(db, &g);
    if (!s.ok()) return s;
  }
  return page;
}

}  // namespace hxdem::server
