// The tube bundle of a case as a flat list of tubes.
#pragma once

#include <string>
#include <vector>

#include "hxdem/v1/case.pb.h"

namespace hxdem::casefile {

// One tube with the case-file paths that produced it, so a problem with the
// tube can name the field to edit.
struct PlacedTube {
  double x = 0;       // centre [m]
  double z = 0;       // centre [m]
  double radius = 0;  // [m]
  std::string name;    // "tubes[3]" or "tubeGrid row 1 column 0"
  std::string x_path;  // field that sets x: "tubes[3].x" or "tubeGrid.columnX[0]"
  std::string z_path;  // field that sets z: "tubes[3].z" or "tubeGrid.rowZ[1]"
  std::string size_path;  // "tubes[3].diameter" or "tubeGrid.diameter"
  bool from_grid = false;  // expanded from tubeGrid (else listed in tubes)
};

// Expands `c.tube_grid` (row-major: every column of row 0, then row 1, ...;
// odd rows shifted by the stagger offset when staggered) followed by
// `c.tubes` in order. Does not check anything; a case giving both gets both.
std::vector<PlacedTube> PlaceTubes(const hxdem::v1::Case& c);

// The stagger shift [m] of odd grid rows: the explicit offset, else half the
// pitch of the first two columns, else 0 (one column, no offset: invalid,
// reported by the validator).
double StaggerOffset(const hxdem::v1::TubeGrid& grid);

}  // namespace hxdem::casefile
