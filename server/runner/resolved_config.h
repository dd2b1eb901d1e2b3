// The study configuration a case resolves to, as JSON: every default applied,
// tubes placed, flow regions and voidage areas derived, the time step the
// engine will use. For tools that must reproduce a run outside hxdem, e.g. the
// LIGGGHTS cross-check (validation/liggghts/), so that they read the areas and
// numbers instead of re-deriving them.
#pragma once

#include <string>

#include "hxdem/study.h"

namespace hxdem::server {

inline constexpr int kResolvedConfigFormatVersion = 1;

// Pretty-printed JSON, lengths in m, times in s, velocities in m/s (physical).
std::string ResolvedConfigJson(const StudyConfig& c);

}  // namespace hxdem::server
