// The study configuration a case resolves to, as JSON: every default applied,
// tubes placed, flow regions and voidage areas derived, the time step the
// engine will use. For tools that must reproduce a run outside hxdem, e.g. the
// LIGGGHTS cross-check (validation/liggghts/), so that they read the areas and
// numbers instead of re-deriving them.
#pragma once

#include <string>
#include <vector>

#include "hxdem/study.h"

namespace hxdem::server {

inline constexpr int kResolvedConfigFormatVersion = 1;

// Pretty-printed JSON, lengths in m, times in s, velocities in m/s (physical).
// `area_notes` (StudyConfigFromCase's: default areas not made or cut at a
// wall, and why) go to analysis.area_notes.
std::string ResolvedConfigJson(const StudyConfig& c, const std::vector<std::string>& area_notes = {});

}  // namespace hxdem::server
