// The human-readable results table that hxdem-run prints at the end of a run:
// RT profile, region velocities (1e-4 m/s), voidages (%), the mass-balance
// check and run statistics, with the time scale K stated.
#pragma once

#include <string>

#include "hxdem/study.h"

namespace hxdem::server {

// Multi-line text, each line ending in '\n'. NaN values print as "n/a".
std::string FormatResultsTable(const StudyResult& r);

}  // namespace hxdem::server
