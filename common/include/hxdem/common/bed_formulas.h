// The bed formulas: the one home of the numbers that both the engine (which
// fills and runs the bed) and the case library (which refuses a case before
// any work starts) compute. Before they lived in both and drifted: the
// validator's particle estimate subtracted every tube and rounded, the
// engine's fill subtracted only the tubes below the fill height and
// truncated, so a case near the limit could pass validation and then be
// refused by the engine.
//
// Header-only and standard-library-only: the engine compiles these inline
// with its own flags (so its results stay bitwise what they were), and the
// case library, which must never depend on the engine, includes the same
// text.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace hxdem::bed {

// Solid fraction the fill aims at once the bed has settled [-] (a poured
// random packing of spheres settles near 0.6).
inline constexpr double kFillPacking = 0.6;

// The largest fill a run accepts unless its caller says otherwise (the
// engine's StudyConfig::max_particles, the case library's Limits, the
// --max-particles flags).
inline constexpr int64_t kDefaultMaxParticles = 200000;

// Rayleigh time of a sphere of radius `radius` [m]:
//   t_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766)   [s]
// (density rho kg/m^3, shear modulus G Pa, Poisson ratio nu).
inline double RayleighTime(double radius, double density, double shear_modulus, double poisson) {
  return std::numbers::pi * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766);
}

// Volume of a sphere of radius r [m^3].
inline double SphereVolumeOfRadius(double r) { return 4.0 / 3.0 * std::numbers::pi * std::pow(r, 3); }

// Number-weighted mean sphere volume of a size mixture [m^3]: add each class
// (diameter [m], number fraction) and read value(); fractions need not sum
// to 1 (they are normalised), 0 when they sum to 0.
class MeanSphereVolume {
 public:
  void Add(double diameter, double number_fraction) {
    sum_ += number_fraction * std::numbers::pi / 6.0 * diameter * diameter * diameter;
    weight_ += number_fraction;
  }
  double value() const { return weight_ > 0 ? sum_ / weight_ : 0.0; }

 private:
  double sum_ = 0.0, weight_ = 0.0;
};

// Cross-section [m^2] in the x-z plane of the tubes whose centre lies below
// the fill height (the tubes the bed surrounds). `Tubes` is any range of
// elements with members `z` and `radius` [m].
template <typename Tubes>
double TubeAreaBelow(const Tubes& tubes, double fill_height) {
  double area = 0.0;
  for (const auto& t : tubes) {
    if (t.z < fill_height) area += std::numbers::pi * t.radius * t.radius;
  }
  return area;
}

// Particles the fill makes: the bed volume from the baffle `bed_bottom` to
// `fill_height` over the width and depth, less the tubes (tube_area, from
// TubeAreaBelow), at kFillPacking, divided by the mean sphere volume;
// truncated. 0 when the mean volume is not positive.
inline int64_t FillCount(double width, double depth, double bed_bottom, double fill_height, double tube_area,
                         double mean_sphere_volume) {
  if (!(mean_sphere_volume > 0)) return 0;
  const double volume = (width * (fill_height - bed_bottom) - tube_area) * depth;
  const double count = kFillPacking * volume / mean_sphere_volume;
  if (!(count > 0)) return 0;
  return static_cast<int64_t>(std::min(count, 9.0e18));
}

// The poured fill (StudyConfig::fill_mode = kPoured, case "fill.mode":
// "FILL_MODE_POURED"): spheres are created in batches, each in a layer of
// kPourLayerDiameters largest diameters whose bottom lies kPourGapDiameters
// above the highest particle top present (the bed, or the stream still
// falling onto it), at random non-overlapping positions filling
// kPourLayerSolidFraction of the layer, moving down at the insertion speed.
// A batch follows every PourBatchPeriod: the time a sphere created at the top
// of the layer needs to fall the layer and the gap freely, so the previous
// batch has left the layer. The drop height onto the bed is thus at most
// (kPourLayerDiameters + kPourGapDiameters) d.
inline constexpr double kPourLayerDiameters = 4.0;
inline constexpr double kPourGapDiameters = 0.5;
inline constexpr double kPourLayerSolidFraction = 0.25;
// The loosest bed, over its whole height during the pour, that the side
// walls and lid of a poured fill leave room for [-]: well below random loose
// packing (0.555 for monodisperse spheres, Onoda & Liniger, Phys. Rev. Lett.
// 64, 2727 (1990)), because a bed a few diameters wide packs looser along
// its walls and its surface is heaped while it is poured (a 7.5 d wide,
// 2.5 d deep slab reached 0.55 m with 232 of the 236 spheres of a 0.45 m
// fill, 0.48 on average: tests/engine/study_checkpoint_test.cc).
inline constexpr double kPourLoosestPacking = 0.4;
inline constexpr double kPourGravity = 9.81;  // [m/s^2], the simulation's |g|

// Seconds between two batches of a pour: free fall over the layer and the gap,
//   T = (sqrt(v0^2 + 2 g h) - v0) / g,  h = (kPourLayerDiameters + kPourGapDiameters) d_max,
// from the insertion speed v0 [m/s] (downward, >= 0).
inline double PourBatchPeriod(double max_diameter, double insertion_speed) {
  const double h = (kPourLayerDiameters + kPourGapDiameters) * max_diameter;
  const double v0 = std::max(insertion_speed, 0.0);
  return (std::sqrt(v0 * v0 + 2.0 * kPourGravity * h) - v0) / kPourGravity;
}

// Height [m] the side walls and the lid of a poured fill must reach: the bed
// from `bed_bottom` to `fill_height`, settled as loosely as
// kPourLoosestPacking instead of kFillPacking, plus the gap and the
// insertion layer above it.
inline double PourWallTop(double bed_bottom, double fill_height, double max_diameter) {
  return bed_bottom + (fill_height - bed_bottom) * kFillPacking / kPourLoosestPacking +
         (kPourLayerDiameters + kPourGapDiameters) * max_diameter;
}

// Particles one batch of a pour creates in a layer of `layer_area` [m^2]
// (width x depth, less what tubes take) at most: kPourLayerSolidFraction of
// the layer's volume in spheres of the mean volume; at least 1.
inline int64_t PourBatchSize(double layer_area, double max_diameter, double mean_sphere_volume) {
  if (!(mean_sphere_volume > 0)) return 1;
  const double layer_volume = layer_area * kPourLayerDiameters * max_diameter;
  const double n = kPourLayerSolidFraction * layer_volume / mean_sphere_volume;
  return n >= 1.0 ? static_cast<int64_t>(std::min(n, 9.0e18)) : 1;
}

// Simulated time [s] a pour of `count` particles takes, estimated with full
// batches over the whole cross-section `width` x `depth` (tubes in the layer
// make smaller batches, so the pour takes somewhat longer).
inline double PourTimeEstimate(int64_t count, double width, double depth, double max_diameter,
                               double mean_sphere_volume, double insertion_speed) {
  if (count <= 0) return 0.0;
  const double batch = static_cast<double>(PourBatchSize(width * depth, max_diameter, mean_sphere_volume));
  return std::ceil(static_cast<double>(count) / batch) * PourBatchPeriod(max_diameter, insertion_speed);
}

// The slowest tracers take about 1.1-1.2 x the mean residence time (paper
// Fig. 4); the discharge estimate allows 25 %.
inline constexpr double kSlowTracerMargin = 1.25;

// Simulated discharge time [s] until the top of the tracer band `band_top`
// [m] has left, with kSlowTracerMargin, capped at `max_physical_time`, at
// baffle speed `speed` [m/s] sped up K times. 0 for a degenerate input.
inline double DischargeTimeEstimate(double band_top, double speed, double time_scale,
                                    double max_physical_time) {
  if (time_scale <= 0 || speed <= 0) return 0.0;
  const double physical = std::min(max_physical_time, kSlowTracerMargin * std::max(band_top, 0.0) / speed);
  return physical / time_scale;
}

// Time steps of `simulated_time` [s] at step `dt` [s]; 0 when dt is not
// positive or the count is not finite; at most 9e18.
inline int64_t StepEstimate(double simulated_time, double dt) {
  if (!(dt > 0)) return 0;
  const double steps = simulated_time / dt;
  if (!std::isfinite(steps)) return 0;
  return static_cast<int64_t>(std::min(steps, 9.0e18));
}

}  // namespace hxdem::bed
