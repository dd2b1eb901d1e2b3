// The group (sweep) forms of `hxdem list`, `hxdem watch` and `hxdem cancel`:
// `--group G` acts on every job of the group SubmitSweep made.

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "client/commands.h"
#include "client/job_format.h"
#include "client/text_table.h"

namespace hxdem::cli {
namespace {

using Stub = hxdem::v1::Simulations::Stub;

// A member whose job was deleted (DeleteJob, retention) has no job: it is
// finished as far as the group is concerned.
bool MemberDone(const hxdem::v1::GroupMember& m) { return !m.has_job() || IsTerminal(m.job().state()); }

std::string MemberState(const hxdem::v1::GroupMember& m) {
  if (!m.has_job()) return "DELETED";
  std::string s = JobStateName(m.job().state());
  if (m.job().cancel_requested() && !IsTerminal(m.job().state())) s += " (cancelling)";
  return s;
}

std::string MemberProgress(const hxdem::v1::GroupMember& m) {
  if (!m.has_job()) return "-";
  const hxdem::v1::Job& j = m.job();
  if (j.state() == hxdem::v1::JOB_STATE_SUCCEEDED) return "done, 100%";
  if (!j.has_progress() || IsTerminal(j.state())) return "-";
  std::string s = PhaseName(j.progress().phase()) + ", " +
                  FormatFixed(100.0 * std::clamp(j.progress().fraction(), 0.0, 1.0), 1) + "%";
  if (j.state() == hxdem::v1::JOB_STATE_RUNNING && j.progress().eta() >= 0) {
    s += ", ETA " + FormatDuration(j.progress().eta());
  }
  return s;
}

// One row per member: its job, its swept values (a column per axis), state, progress.
std::string FormatGroupTable(const hxdem::v1::JobGroup& g) {
  std::vector<std::string> header = {"JOB"};
  for (const hxdem::v1::SweepAxis& a : g.axes()) header.push_back(a.field());
  header.insert(header.end(), {"STATE", "PROGRESS"});
  TextTable t(header);
  for (const hxdem::v1::GroupMember& m : g.members()) {
    std::vector<std::string> row = {m.job_id()};
    for (int i = 0; i < g.axes_size(); ++i) row.push_back(i < m.values_size() ? m.values(i).value() : "?");
    row.push_back(MemberState(m));
    row.push_back(MemberProgress(m));
    t.AddRow(row);
  }
  return t.Render();
}

// "4 jobs: 1 RUNNING, 3 QUEUED"
std::string GroupCounts(const hxdem::v1::JobGroup& g) {
  std::map<std::string, int> counts;
  for (const hxdem::v1::GroupMember& m : g.members()) ++counts[m.has_job() ? JobStateName(m.job().state()) : "DELETED"];
  std::string s = std::to_string(g.members_size()) + (g.members_size() == 1 ? " job" : " jobs") + ":";
  bool first = true;
  for (const char* state : {"QUEUED", "RUNNING", "SUCCEEDED", "FAILED", "CANCELLED", "DELETED"}) {
    if (counts[state] == 0) continue;
    s += std::string(first ? " " : ", ") + std::to_string(counts[state]) + " " + state;
    first = false;
  }
  return s;
}

grpc::Status LookUpGroup(Session& session, const std::string& group_id, hxdem::v1::JobGroup* group) {
  hxdem::v1::GetGroupRequest request;
  request.set_group_id(group_id);
  return session.Unary(&Stub::GetGroup, request, group);
}

// The command's outcome once every member has finished.
CommandStatus GroupOutcome(const hxdem::v1::JobGroup& g) {
  std::string failed, cancelled;
  int n_failed = 0, n_cancelled = 0;
  for (const hxdem::v1::GroupMember& m : g.members()) {
    if (!m.has_job()) continue;
    if (m.job().state() == hxdem::v1::JOB_STATE_FAILED) {
      ++n_failed;
      if (failed.empty()) failed = m.job_id() + ": " + m.job().error();
    } else if (m.job().state() == hxdem::v1::JOB_STATE_CANCELLED) {
      ++n_cancelled;
    }
  }
  const std::string head = "group " + g.id() + ": " + GroupCounts(g);
  if (n_failed > 0) return CliError{ExitCode::kJobFailed, head + " (first failure, " + failed + ")"};
  if (n_cancelled > 0) return CliError{ExitCode::kJobCancelled, head};
  return {};
}

constexpr std::chrono::milliseconds kPollInterval(1000);
constexpr std::chrono::seconds kReconnectFor(300);

}  // namespace

grpc::Status LookUpGroupForCli(Session& session, const std::string& group_id, hxdem::v1::JobGroup* group) {
  return LookUpGroup(session, group_id, group);
}

CommandStatus RunListGroup(const std::string& group_id, Session& session, const Io& io) {
  hxdem::v1::JobGroup group;
  const grpc::Status status = LookUpGroup(session, group_id, &group);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "look up group " + group_id);
  io.out << FormatGroupTable(group);
  io.err << "hxdem: group " << group.id() << ", " << GroupCounts(group) << '\n';
  return {};
}

CommandStatus WatchGroupUntilDone(const std::string& group_id, Session& session, const Io& io) {
  // On a terminal the table is redrawn in place; elsewhere (a log, a pipe)
  // a member's line is printed when its state changes.
  std::map<std::string, std::string> printed;  // job id -> the state last printed
  int drawn_lines = 0;
  auto outage_since = std::chrono::steady_clock::time_point::min();
  for (;;) {
    hxdem::v1::JobGroup group;
    const grpc::Status status = LookUpGroup(session, group_id, &group);
    if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
      const auto now = std::chrono::steady_clock::now();
      if (outage_since == std::chrono::steady_clock::time_point::min()) {
        outage_since = now;
        io.err << "hxdem: lost " << session.address() << " (" << status.error_message()
               << "); retrying for up to " << FormatDuration(kReconnectFor.count())
               << " (Ctrl-C stops watching, not the jobs)\n";
      }
      if (now - outage_since < kReconnectFor) {
        std::this_thread::sleep_for(kPollInterval);
        continue;
      }
    }
    if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "watch group " + group_id);
    outage_since = std::chrono::steady_clock::time_point::min();
    const bool done = std::all_of(group.members().begin(), group.members().end(), MemberDone);
    if (io.out_is_terminal) {
      const std::string table = FormatGroupTable(group) + "group " + group.id() + ", " + GroupCounts(group) + "\n";
      // Up over the previous drawing, then rewrite every line cleared.
      if (drawn_lines > 0) io.out << "\x1b[" << drawn_lines << "F";
      drawn_lines = 0;
      size_t start = 0;
      while (start < table.size()) {
        const size_t nl = table.find('\n', start);
        io.out << "\x1b[2K" << table.substr(start, nl - start) << '\n';
        ++drawn_lines;
        start = nl + 1;
      }
    } else {
      for (const hxdem::v1::GroupMember& m : group.members()) {
        const std::string state = MemberState(m);
        if (printed[m.job_id()] == state) continue;
        printed[m.job_id()] = state;
        io.out << m.job_id() << "  " << SweptValues(m.values()) << "  " << state;
        if (m.has_job() && m.job().state() == hxdem::v1::JOB_STATE_FAILED) io.out << ": " << m.job().error();
        io.out << '\n';
      }
    }
    io.out.flush();
    if (done) {
      CommandStatus outcome = GroupOutcome(group);
      if (outcome.ok()) {
        io.err << "hxdem: group " << group.id() << ": every job SUCCEEDED; compare them with `hxdem compare --group "
               << group.id() << " --out DIR`\n";
      }
      return outcome;
    }
    std::this_thread::sleep_for(kPollInterval);
  }
}

CommandStatus RunCancelGroup(const std::string& group_id, Session& session, const Io& io) {
  hxdem::v1::CancelGroupRequest request;
  request.set_group_id(group_id);
  hxdem::v1::JobGroup group;
  const grpc::Status status = session.Unary(&Stub::CancelGroup, request, &group);
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "cancel group " + group_id);
  io.out << FormatGroupTable(group);
  io.out << "group " << group.id() << " cancel requested: " << GroupCounts(group)
         << (std::all_of(group.members().begin(), group.members().end(), MemberDone)
                 ? ""
                 : "; running jobs stop within about a second")
         << '\n';
  return {};
}

}  // namespace hxdem::cli
