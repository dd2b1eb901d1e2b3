// The JSON form of a job's results: protobuf's JSON mapping of
// hxdem.v1.JobResults (lowerCamelCase, the convention of case files). One
// function for every writer of it: `hxdem results --json` (client) and the
// summary.json a run leaves in its output directory (runner), so the two are
// the same document.
#pragma once

#include <string>

#include "hxdem/v1/service.pb.h"

namespace hxdem::casefile {

// Multi-line JSON ending with '\n'; zeros are printed (they are results too,
// e.g. vx = 0). Returns "" only if serialization fails (it cannot for a
// well-formed message).
std::string JobResultsToJson(const hxdem::v1::JobResults& r);

}  // namespace hxdem::casefile
