// Validation of the geometry: exchanger box, tube bundle, baffle, tracer band.
//
// Comparisons are written so that a NaN fails none of them: non-finite values
// are reported once, by CheckFinite, rather than again here.
#include <cmath>
#include <string>

#include "proto/case/case_validation_internal.h"
#include "hxdem/common/bed_formulas.h"
#include "hxdem/case/case_defaults.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {
namespace {

using hxdem::v1::Case;

void CheckPositive(double v, const std::string& field, const char* what, ViolationList* out) {
  if (v <= 0) {
    out->Add(field, what + std::string(" must be > 0 m, got ") + Num(v) + " m; give a positive length");
  }
}

void CheckExchanger(const Case& d, ViolationList* out) {
  const auto& ex = d.exchanger();
  const double d_max = MaxDiameter(d);
  CheckPositive(ex.width(), "exchanger.width", "the width", out);
  CheckPositive(ex.height(), "exchanger.height", "the height", out);
  CheckPositive(ex.depth(), "exchanger.depth", "the depth", out);
  CheckPositive(ex.fill_height(), "exchanger.fillHeight", "the fill height", out);

  if (d_max > 0) {
    const std::string dm = Num(d_max) + " m";
    if (ex.width() > 0 && ex.width() < d_max) {
      out->Add("exchanger.width", "the width " + Num(ex.width()) +
                                      " m is less than one particle diameter (" + dm +
                                      "), so the bed cannot hold a particle: make it at least " + dm +
                                      " or use smaller particles");
    }
    if (ex.depth() > 0 && ex.depth() < d_max) {
      out->Add("exchanger.depth", "the depth " + Num(ex.depth()) +
                                      " m is less than one particle diameter (" + dm +
                                      "), so the bed cannot hold a particle: make it at least " + dm +
                                      " or use smaller particles");
    } else if (ex.periodic_depth() && ex.depth() > 0 && ex.depth() < 2.2 * d_max) {
      // Minimum-image convention: a particle may touch only one image of a
      // neighbour, which needs depth >= 2 x the largest contact distance
      // (largest diameter with 10 % margin for neighbour search).
      out->Add("exchanger.depth", "the periodic depth " + Num(ex.depth()) +
                                      " m is shorter than 2 x 1.1 x the largest diameter (" +
                                      Num(2.2 * d_max) +
                                      " m), the minimum-image limit: make the depth at least " +
                                      Num(2.2 * d_max) + " m or set periodicDepth to false");
    }
    const double bed = ex.fill_height() - d.baffle().z0();
    if (ex.fill_height() > 0 && bed < d_max) {
      out->Add("exchanger.fillHeight", "the bed from the baffle (z=" + Num(d.baffle().z0()) +
                                           " m) to the fill height " + Num(ex.fill_height()) +
                                           " m is less than one particle diameter (" + dm +
                                           "): raise fillHeight");
    }
  }
  if (ex.height() > 0 && ex.fill_height() > 0 && ex.fill_height() < ex.height()) {
    out->Add("exchanger.fillHeight",
             "the fill height " + Num(ex.fill_height()) + " m is below the inlet at z=" +
                 Num(ex.height()) +
                 " m: the bed must fill the exchanger and a storage section above it; set "
                 "fillHeight >= height (the reference case uses height + 1.0 m)");
  }
  if (ex.wall_top() < 0) {
    out->Add("exchanger.wallTop", "the wall top must be >= 0 m (0: automatic, 2 diameters above the fill), got " +
                                      Num(ex.wall_top()) + " m");
  } else if (ex.wall_top() > 0 && ex.wall_top() < ex.fill_height()) {
    out->Add("exchanger.wallTop", "the side walls end at z=" + Num(ex.wall_top()) +
                                      " m, below the fill height " + Num(ex.fill_height()) +
                                      " m: raise wallTop above fillHeight or set it to 0 (automatic)");
  }
  if (ex.outlet_extension() < 0) {
    out->Add("exchanger.outletExtension", "must be >= 0 m, got " + Num(ex.outlet_extension()) +
                                              " m; it is how far the side walls continue below z=0");
  }
}

// The fill: a poured bed needs an insertion speed that is a pour, and side
// walls tall enough for its insertion layer above a loosely settled bed.
void CheckFill(const Case& d, ViolationList* out) {
  const auto& f = d.fill();
  if (f.insertion_speed() < 0 || f.insertion_speed() > kMaxInsertionSpeed) {
    out->Add("fill.insertionSpeed", "the insertion speed must lie in [0, " + Num(kMaxInsertionSpeed) +
                                        "] m/s (downward; 0.5 is the default), got " +
                                        Num(f.insertion_speed()) + " m/s");
  }
  if (f.mode() != hxdem::v1::FILL_MODE_POURED) return;
  const auto& ex = d.exchanger();
  const double d_max = MaxDiameter(d);
  const double need = bed::PourWallTop(d.baffle().z0(), ex.fill_height(), d_max);
  if (ex.wall_top() > 0 && ex.fill_height() > 0 && d_max > 0 && ex.wall_top() < need) {
    out->Add("exchanger.wallTop",
             "a poured fill needs side walls up to z=" + Num(need) + " m (the bed to fillHeight " +
                 Num(ex.fill_height()) + " m settled as loosely as " + Num(bed::kPourLoosestPacking) +
                 ", then the insertion layer " + Num(bed::kPourLayerDiameters + bed::kPourGapDiameters) +
                 " diameters high above it), but wallTop is " + Num(ex.wall_top()) +
                 " m: raise wallTop to at least " + Num(need) + " m or set it to 0 (automatic)");
  }
}

// The field to report for one coordinate of a tube: the tube itself for a
// listed tube ("tubes[3]"), the grid entry that sets the coordinate for a
// grid tube ("tubeGrid.columnX[1]").
std::string TubeField(const PlacedTube& t, bool x_axis) {
  if (!t.from_grid) return t.name;
  return x_axis ? t.x_path : t.z_path;
}
std::string TubePrefix(const PlacedTube& t) { return t.from_grid ? t.name + ": " : ""; }

void CheckTubes(const Case& d, ViolationList* out) {
  if (d.has_tube_grid() && d.tubes_size() > 0) {
    out->Add("tubeGrid", "both tubeGrid and tubes are given: describe the bundle with one of them "
                         "(add extra tubes to the list, or express the list as a grid)");
  }
  if (d.has_tube_grid()) {
    const auto& g = d.tube_grid();
    if (g.column_x_size() == 0) {
      out->Add("tubeGrid.columnX", "a tube grid needs at least one column x [m]; "
                                   "add one or remove tubeGrid for an exchanger without tubes");
    }
    if (g.row_z_size() == 0) {
      out->Add("tubeGrid.rowZ", "a tube grid needs at least one row z [m]; "
                                "add one or remove tubeGrid for an exchanger without tubes");
    }
    if (g.diameter() <= 0) {
      out->Add("tubeGrid.diameter", "the tube diameter must be > 0 m, got " + Num(g.diameter()) +
                                        " m (0 is also what an absent diameter reads as)");
    }
    if (g.staggered() && g.column_x_size() < 2 && !g.has_stagger_offset() && g.row_z_size() > 1) {
      out->Add("tubeGrid.staggerOffset",
               "a staggered grid with one column has no column pitch to shift by: "
               "give staggerOffset [m] or set staggered to false");
    }
  }
  for (int j = 0; j < d.tubes_size(); ++j) {
    if (d.tubes(j).diameter() <= 0) {
      out->Add("tubes[" + std::to_string(j) + "].diameter",
               "the tube diameter must be > 0 m, got " + Num(d.tubes(j).diameter()) + " m");
    }
  }

  const auto& ex = d.exchanger();
  const auto tubes = PlaceTubes(d);
  for (const auto& t : tubes) {
    if (!(t.radius > 0) || !std::isfinite(t.x) || !std::isfinite(t.z)) continue;
    const std::string at_x = "centre x=" + Num(t.x) + " m with radius " + Num(t.radius) + " m";
    const std::string at_z = "centre z=" + Num(t.z) + " m with radius " + Num(t.radius) + " m";
    if (t.x - t.radius < 0) {
      out->Add(TubeField(t, true), TubePrefix(t) + at_x + " crosses the left wall at x=0.0 m: "
                                       "move it to x >= " + Num(t.radius) + " m or make it smaller");
    }
    if (ex.width() > 0 && t.x + t.radius > ex.width()) {
      out->Add(TubeField(t, true), TubePrefix(t) + at_x + " crosses the right wall at x=" +
                                       Num(ex.width()) + " m: move it to x <= " +
                                       Num(ex.width() - t.radius) + " m or make it smaller");
    }
    if (t.z - t.radius < 0) {
      out->Add(TubeField(t, false), TubePrefix(t) + at_z + " crosses the outlet at z=0.0 m: "
                                        "move it to z >= " + Num(t.radius) + " m or make it smaller");
    }
    if (ex.height() > 0 && t.z + t.radius > ex.height()) {
      out->Add(TubeField(t, false), TubePrefix(t) + at_z + " crosses the inlet at z=" +
                                        Num(ex.height()) + " m: move it to z <= " +
                                        Num(ex.height() - t.radius) + " m or make it smaller");
    }
  }
  // Pairwise overlap; bundles hold tens of tubes, so O(n^2) is fine.
  for (size_t b = 0; b < tubes.size(); ++b) {
    for (size_t a = 0; a < b; ++a) {
      const auto& ta = tubes[a];
      const auto& tb = tubes[b];
      if (!(ta.radius > 0) || !(tb.radius > 0)) continue;
      const double dist = std::hypot(tb.x - ta.x, tb.z - ta.z);
      if (dist < ta.radius + tb.radius) {
        out->Add(tb.from_grid ? std::string("tubeGrid") : tb.name,
                 TubePrefix(tb) + "overlaps " + ta.name + ": centres " + Num(dist) +
                     " m apart, less than the sum of the radii " + Num(ta.radius + tb.radius) +
                     " m; move the tubes apart or make them smaller");
      }
    }
  }
}

void CheckBaffleAndTracer(const Case& d, ViolationList* out) {
  const auto& ex = d.exchanger();
  const double z0 = d.baffle().z0();
  if (d.baffle().speed() <= 0) {
    out->Add("baffle.speed", "the baffle speed must be > 0 m/s (downward), got " +
                                 Num(d.baffle().speed()) + " m/s; the paper uses 6e-4 m/s");
  }
  if (z0 > 0) {
    out->Add("baffle.z0", "the baffle starts at z=" + Num(z0) +
                              " m, above the outlet (z=0.0 m): start it at or below the outlet, z0 <= 0");
  } else if (ex.outlet_extension() > 0 && z0 < -ex.outlet_extension()) {
    out->Add("baffle.z0", "the baffle starts at z=" + Num(z0) +
                              " m, below the end of the side walls at z=" +
                              Num(-ex.outlet_extension()) +
                              " m: raise z0 or lengthen exchanger.outletExtension");
  }

  const auto& tr = d.tracer();
  if (tr.band_case() == hxdem::v1::Tracer::kThickness) {
    if (tr.thickness() <= 0) {
      out->Add("tracer.thickness", "the tracer layer thickness must be > 0 m, got " +
                                       Num(tr.thickness()) + " m; one particle diameter is usual");
    } else if (ex.height() - tr.thickness() < z0) {
      out->Add("tracer.thickness", "a layer " + Num(tr.thickness()) + " m thick below the inlet (z=" +
                                       Num(ex.height()) + " m) reaches below the baffle at z=" +
                                       Num(z0) + " m, outside the bed: make it thinner");
    }
  } else if (tr.band_case() == hxdem::v1::Tracer::kZBand) {
    const auto& band = tr.z_band();
    if (!(band.z0() < band.z1())) {
      out->Add("tracer.zBand", "the band needs z0 < z1, got [" + Num(band.z0()) + ", " +
                                   Num(band.z1()) + "] m");
    } else if (band.z0() < z0 || band.z1() > ex.fill_height()) {
      out->Add("tracer.zBand", "the band [" + Num(band.z0()) + ", " + Num(band.z1()) +
                                   "] m lies outside the bed [" + Num(z0) + ", " +
                                   Num(ex.fill_height()) + "] m (baffle to fill height): move it inside");
    }
  }
}

}  // namespace

void CheckGeometry(const Case& d, ViolationList* out) {
  CheckExchanger(d, out);
  CheckFill(d, out);
  CheckTubes(d, out);
  CheckBaffleAndTracer(d, out);
}

}  // namespace hxdem::casefile
