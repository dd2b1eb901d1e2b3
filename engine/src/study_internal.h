// Helpers shared by the study's source files (internal).
#pragma once

#include <optional>
#include <vector>

#include "hxdem/study.h"

namespace hxdem::internal {

double MaxDiameter(const StudyConfig& c);
// Distinct x positions of tube centres (1 mm tolerance), sorted.
std::vector<double> TubeColumns(const StudyConfig& c);
// `r` cut at the side walls x = 0 and x = width; nullopt if no room is left
// (under 1e-9 of the width, a rounding error, wide).
std::optional<Rect> InsideWalls(Rect r, double width);

// splitmix64: a small, fast, well-mixed generator; its whole state is one
// integer, so it checkpoints trivially.
struct Rng {
  uint64_t state;
  uint64_t Next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }  // [0, 1)
};

}  // namespace hxdem::internal
