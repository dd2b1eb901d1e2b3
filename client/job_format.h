// Text forms of jobs for `hxdem status`, `hxdem list`, `hxdem submit` and
// the progress bar: state and phase names, the job detail view, the job table.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hxdem/v1/service.pb.h"
#include "client/progress_bar.h"

namespace hxdem::cli {

// "QUEUED", "RUNNING", "SUCCEEDED", "FAILED", "CANCELLED" ("UNSPECIFIED" otherwise).
std::string JobStateName(hxdem::v1::JobState s);

// "queued", "filling", ..., "done" ("starting" for PHASE_UNSPECIFIED).
std::string PhaseName(hxdem::v1::Phase p);

// Accepts "running", "RUNNING" or "JOB_STATE_RUNNING" (any case); nullopt otherwise.
std::optional<hxdem::v1::JobState> ParseJobState(const std::string& text);

// Names accepted by ParseJobState, for error messages: "queued, running, ...".
std::string JobStateChoices();

bool IsTerminal(hxdem::v1::JobState s);

// Unix milliseconds as UTC "2024-05-01 12:00:00Z"; "-" for 0 (never).
std::string FormatUnixMs(int64_t unix_ms);

// "a=1,b=2" in key order (labels are a map; sorted for stable output).
std::string FormatLabels(const google::protobuf::Map<std::string, std::string>& labels);

// "timeScale=1000, tubeGrid.diameter=0.10": a sweep member named by its
// swept values (GroupMember.values, Job.group_values).
std::string SweptValues(const google::protobuf::RepeatedPtrField<hxdem::v1::SweepValue>& values);

// Key/value lines for `hxdem status`: id, state, error, progress, times, ...
std::string FormatJobDetail(const hxdem::v1::Job& job);

// One row per job: ID, STATE, PHASE, DONE, PRIORITY, CREATED, LABELS.
std::string FormatJobTable(const std::vector<hxdem::v1::Job>& jobs);

// The progress bar's view of a job's progress (phase name from the job state
// when the job is not running, e.g. "queued").
ProgressSnapshot ToSnapshot(const hxdem::v1::Progress& p);

}  // namespace hxdem::cli
