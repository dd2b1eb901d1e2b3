// Reading a bed (sphere positions and radii) from a text file: the bed that
// bench/vs_liggghts.sh settles with LIGGGHTS, so hxdem steps the same spheres.
//
// Format: one sphere per line, "id x y z radius" (SI units, whitespace
// separated); blank lines and lines starting with '#' are skipped.
#pragma once

#include <string>
#include <vector>

#include "hxdem/common/status.h"
#include "bench/slab_bed.h"

namespace hxdem::bench {

// Fails with the file name and line number of the first malformed line, or
// when the file cannot be read or holds no sphere.
Result<std::vector<Sphere>> ReadBedFile(const std::string& path);

}  // namespace hxdem::bench
