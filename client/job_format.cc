#include "client/job_format.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <ctime>
#include <map>

#include "client/text_table.h"

namespace hxdem::cli {
namespace {

using hxdem::v1::Job;
using hxdem::v1::JobState;
using hxdem::v1::Phase;

constexpr JobState kNamedStates[] = {hxdem::v1::JOB_STATE_QUEUED, hxdem::v1::JOB_STATE_RUNNING,
                                     hxdem::v1::JOB_STATE_SUCCEEDED, hxdem::v1::JOB_STATE_FAILED,
                                     hxdem::v1::JOB_STATE_CANCELLED};

std::string Upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Percent(double fraction) { return FormatFixed(100.0 * std::clamp(fraction, 0.0, 1.0), 1) + "%"; }

}  // namespace

std::string JobStateName(JobState s) {
  switch (s) {
    case hxdem::v1::JOB_STATE_QUEUED: return "QUEUED";
    case hxdem::v1::JOB_STATE_RUNNING: return "RUNNING";
    case hxdem::v1::JOB_STATE_SUCCEEDED: return "SUCCEEDED";
    case hxdem::v1::JOB_STATE_FAILED: return "FAILED";
    case hxdem::v1::JOB_STATE_CANCELLED: return "CANCELLED";
    default: return "UNSPECIFIED";
  }
}

std::string PhaseName(Phase p) {
  switch (p) {
    case hxdem::v1::PHASE_QUEUED: return "queued";
    case hxdem::v1::PHASE_FILLING: return "filling";
    case hxdem::v1::PHASE_SETTLING: return "settling";
    case hxdem::v1::PHASE_DISCHARGING: return "discharging";
    case hxdem::v1::PHASE_ANALYSING: return "analysing";
    case hxdem::v1::PHASE_WRITING: return "writing";
    case hxdem::v1::PHASE_DONE: return "done";
    default: return "starting";
  }
}

std::optional<JobState> ParseJobState(const std::string& text) {
  std::string t = Upper(text);
  if (t.rfind("JOB_STATE_", 0) == 0) t = t.substr(10);
  for (JobState s : kNamedStates) {
    if (JobStateName(s) == t) return s;
  }
  return std::nullopt;
}

std::string JobStateChoices() {
  std::string s;
  for (JobState st : kNamedStates) {
    if (!s.empty()) s += ", ";
    s += Lower(JobStateName(st));
  }
  return s;
}

bool IsTerminal(JobState s) {
  return s == hxdem::v1::JOB_STATE_SUCCEEDED || s == hxdem::v1::JOB_STATE_FAILED ||
         s == hxdem::v1::JOB_STATE_CANCELLED;
}

std::string FormatUnixMs(int64_t unix_ms) {
  if (unix_ms <= 0) return "-";
  const std::time_t secs = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%SZ", &tm);
  return buf;
}

std::string FormatLabels(const google::protobuf::Map<std::string, std::string>& labels) {
  const std::map<std::string, std::string> sorted(labels.begin(), labels.end());
  std::string s;
  for (const auto& [k, v] : sorted) {
    if (!s.empty()) s += ',';
    s += k + "=" + v;
  }
  return s;
}

std::string SweptValues(const google::protobuf::RepeatedPtrField<hxdem::v1::SweepValue>& values) {
  std::string s;
  for (const hxdem::v1::SweepValue& v : values) s += (s.empty() ? "" : ", ") + v.field() + "=" + v.value();
  return s;
}

std::string FormatJobDetail(const Job& job) {
  std::string s;
  auto line = [&s](const std::string& key, const std::string& value) {
    std::string k = key + ":";
    k.resize(std::max<size_t>(k.size(), 12), ' ');
    s += k + ' ' + value + '\n';
  };
  std::string state = JobStateName(job.state());
  if (job.cancel_requested() && !IsTerminal(job.state())) state += " (cancel requested)";
  line("job", job.id());
  line("state", state);
  if (!job.error().empty()) line("error", job.error());
  // The stored progress of a finished job is its last report before the end
  // (refreshed every ~2 s), not the end itself: hide it for a job that
  // SUCCEEDED, label it for one that failed or was cancelled.
  if (job.has_progress() && job.state() != hxdem::v1::JOB_STATE_SUCCEEDED) {
    const hxdem::v1::Progress& p = job.progress();
    std::string prog = PhaseName(p.phase()) + ", " + Percent(p.fraction());
    if (!IsTerminal(job.state())) prog += ", ETA " + FormatDuration(p.eta());
    line(IsTerminal(job.state()) ? "last report" : "progress", prog);
    if (p.tracers_total() > 0) {
      line("tracers", std::to_string(p.tracers_out()) + "/" + std::to_string(p.tracers_total()) + " out");
    }
    if (p.particles() > 0) line("particles", std::to_string(p.particles()));
    if (p.physical_time() > 0) line("discharge", FormatFixed(p.physical_time(), 1) + " s physical");
  }
  if (!job.owner().empty()) line("owner", job.owner());
  line("priority", std::to_string(job.priority()));
  if (!job.labels().empty()) line("labels", FormatLabels(job.labels()));
  if (!job.group_id().empty()) {
    line("group", job.group_id() + (job.group_values().empty() ? "" : " (" + SweptValues(job.group_values()) + ")"));
  }
  if (!job.case_().name().empty()) line("case", job.case_().name());
  line("case hash", job.case_hash());
  if (!job.request_id().empty()) line("request id", job.request_id());
  line("created", FormatUnixMs(job.created_unix_ms()));
  line("started", FormatUnixMs(job.started_unix_ms()));
  line("finished", FormatUnixMs(job.finished_unix_ms()));
  line("attempts", std::to_string(job.attempts()));
  if (job.interruptions() > 0) {
    line("interrupted", std::to_string(job.interruptions()) + " time" + (job.interruptions() == 1 ? "" : "s") +
                            " by a server that died");
  }
  if (job.state() == hxdem::v1::JOB_STATE_RUNNING && job.heartbeat_unix_ms() > 0) {
    line("heartbeat", FormatUnixMs(job.heartbeat_unix_ms()));
  }
  return s;
}

std::string FormatJobTable(const std::vector<Job>& jobs) {
  TextTable t({"ID", "STATE", "PHASE", "DONE", "PRIORITY", "CREATED", "LABELS"});
  for (const Job& j : jobs) {
    std::string phase = "-", done = "-";
    if (j.state() == hxdem::v1::JOB_STATE_SUCCEEDED) {
      phase = PhaseName(hxdem::v1::PHASE_DONE);  // the stored progress may predate the end
      done = Percent(1.0);
    } else if (j.has_progress()) {
      phase = PhaseName(j.progress().phase());
      done = Percent(j.progress().fraction());
    }
    t.AddRow({j.id(), JobStateName(j.state()), phase, done, std::to_string(j.priority()),
              FormatUnixMs(j.created_unix_ms()), FormatLabels(j.labels())});
  }
  return t.Render();
}

ProgressSnapshot ToSnapshot(const hxdem::v1::Progress& p) {
  ProgressSnapshot s;
  s.phase = PhaseName(p.phase());
  s.fraction = p.fraction();
  s.eta_seconds = p.eta();
  s.tracers_out = p.tracers_out();
  s.tracers_total = p.tracers_total();
  s.physical_time = p.physical_time();
  s.time_scale = p.time_scale();
  s.replica = p.replica();
  s.replicas = p.replicas();
  return s;
}

}  // namespace hxdem::cli
