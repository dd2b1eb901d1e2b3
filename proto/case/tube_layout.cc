#include "hxdem/case/tube_layout.h"

#include <string>

namespace hxdem::casefile {

double StaggerOffset(const hxdem::v1::TubeGrid& grid) {
  if (grid.has_stagger_offset()) return grid.stagger_offset();
  if (grid.column_x_size() >= 2) return 0.5 * (grid.column_x(1) - grid.column_x(0));
  return 0.0;
}

std::vector<PlacedTube> PlaceTubes(const hxdem::v1::Case& c) {
  std::vector<PlacedTube> tubes;
  if (c.has_tube_grid()) {
    const auto& g = c.tube_grid();
    const double shift = g.staggered() ? StaggerOffset(g) : 0.0;
    for (int k = 0; k < g.row_z_size(); ++k) {
      const bool shifted = (k % 2) == 1;
      for (int i = 0; i < g.column_x_size(); ++i) {
        PlacedTube t;
        t.x = g.column_x(i) + (shifted ? shift : 0.0);
        t.z = g.row_z(k);
        t.radius = 0.5 * g.diameter();
        t.name = "tubeGrid row " + std::to_string(k) + " column " + std::to_string(i);
        t.x_path = "tubeGrid.columnX[" + std::to_string(i) + "]";
        t.z_path = "tubeGrid.rowZ[" + std::to_string(k) + "]";
        t.size_path = "tubeGrid.diameter";
        t.from_grid = true;
        tubes.push_back(std::move(t));
      }
    }
  }
  for (int j = 0; j < c.tubes_size(); ++j) {
    const auto& s = c.tubes(j);
    const std::string base = "tubes[" + std::to_string(j) + "]";
    tubes.push_back(PlacedTube{s.x(), s.z(), 0.5 * s.diameter(), base, base + ".x", base + ".z",
                               base + ".diameter", false});
  }
  return tubes;
}

}  // namespace hxdem::casefile
