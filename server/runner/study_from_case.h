// Translation of a case file (hxdem.v1.Case) into the engine's StudyConfig.
//
// Lives with the runner, not in the case library, because it needs the engine:
// the case library (proto/case/) must stay engine-free for the client.
#pragma once

#include <string>
#include <vector>

#include "hxdem/study.h"
#include "hxdem/v1/case.pb.h"

namespace hxdem::server {

// The StudyConfig a case describes.
//
// REQUIRES: hxdem::casefile::ValidateCase(c, limits) returned no violation.
// An invalid case gives an unspecified (but memory-safe) config; the engine's
// precondition guard (CheckStudyConfig, in RunStudy) refuses what it cannot run.
//
// Defaults are those of hxdem::casefile::WithDefaults (documented in
// proto/hxdem/v1/case.proto). The tube grid, staggered rows included, becomes
// one TubeSpec per tube (grid first, row by row, then the listed tubes). Empty
// `analysis.regions` / `analysis.voidageAreas` become hxdem::DefaultRegions /
// DefaultVoidageAreas of the resulting geometry. `max_particles` keeps the
// StudyConfig default: it is a server limit, not part of the case; callers
// set it from their own limits. `area_notes` (may be null) gets the default
// areas' notes: each one not made or cut at a wall, and why (DefaultRegions);
// none for areas the case gives.
hxdem::StudyConfig StudyConfigFromCase(const hxdem::v1::Case& c, std::vector<std::string>* area_notes = nullptr);

}  // namespace hxdem::server
