// The results summary as JSON: what the server stores in SQLite with the job
// and what DIR/summary.json holds. Self-describing: every key with a
// dimension names its unit ("vz_m_per_s", "dt_s"); keys without a suffix are
// dimensionless or counts. Numbers that are not available (NaN) are null.
//
// Top-level keys: format, format_version, engine_version, case_hash,
// time_scale_K, run{...}, tracers{...}, residence[...], rt_profile[...],
// regions[...], voidages[...], mass_balance[...], field{...}, config{...}.
// Times are physical (simulated x K), velocities physical (simulated / K).
#pragma once

#include <string>

#include "hxdem/study.h"

namespace hxdem::server {

inline constexpr int kSummaryFormatVersion = 1;

std::string ResultsSummaryJson(const StudyResult& r, const StudyConfig& c,
                               const std::string& case_hash);

}  // namespace hxdem::server
