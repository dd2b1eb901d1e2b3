// `hxdem results` output: the tabular results of a job as a readable table,
// as JSON (protobuf's JSON mapping of JobResults, lowerCamelCase, the same
// convention as case files) or as CSV.
//
// Units in the table: residence times [s] physical, RT [-], region velocities
// in 1e-4 m/s (the paper's scale: 6.5 means 6.5e-4 m/s; vz < 0 is downward),
// voidages in %, fluxes in m^3/s. CSV keeps SI units throughout, one value per
// row: section,item,quantity,value,unit, so a spreadsheet can pivot it.
#pragma once

#include <string>

#include "hxdem/v1/service.pb.h"

namespace hxdem::cli {

std::string FormatResultsTable(const hxdem::v1::JobResults& r);

std::string FormatResultsCsv(const hxdem::v1::JobResults& r);

// casefile::JobResultsToJson: the same document as a run's summary.json.
std::string FormatResultsJson(const hxdem::v1::JobResults& r);

}  // namespace hxdem::cli
