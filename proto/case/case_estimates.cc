// Size estimates of a study, used to refuse cases that would overrun a
// machine before any work starts. They are estimates (a random fill's
// packing varies by a few per cent), not promises.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "case_estimates_internal.h"
#include "hxdem/case/case_defaults.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {

namespace {
constexpr double kRandomPacking = 0.6;   // solid fraction of a poured bed [-]
constexpr double kSlowTracerMargin = 1.25;  // slowest tracers take ~1.1-1.2 x the mean (paper Fig. 4)
}  // namespace

double RayleighTimeOfCase(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const auto& m = d.materials().particle();
  const double radius = 0.5 * MinDiameter(d);
  if (radius <= 0 || m.density() <= 0 || m.shear_modulus() <= 0) return 0.0;
  return std::numbers::pi * radius * std::sqrt(m.density() / m.shear_modulus()) /
         (0.1631 * m.poisson() + 0.8766);
}

double TimeStepOfCase(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  if (d.numerics().dt() > 0) return d.numerics().dt();
  return d.numerics().dt_fraction() * RayleighTimeOfCase(d);
}

double ExpectedDischargeTime(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const double k = d.time_scale();
  const double speed = d.baffle().speed();
  if (k <= 0 || speed <= 0) return 0.0;
  const double top = d.tracer().band_case() == hxdem::v1::Tracer::kZBand ? d.tracer().z_band().z1()
                                                                          : d.exchanger().height();
  const double physical = std::min(d.stop().max_physical_time(),
                                   kSlowTracerMargin * std::max(top, 0.0) / speed);
  return physical / k;
}

int64_t EstimateParticleCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const auto& ex = d.exchanger();
  const double bed_height = ex.fill_height() - d.baffle().z0();
  if (ex.width() <= 0 || ex.depth() <= 0 || bed_height <= 0) return 0;
  double area = ex.width() * bed_height;  // x-z cross-section of the bed [m^2]
  for (const auto& t : PlaceTubes(d)) area -= std::numbers::pi * t.radius * t.radius;
  area = std::max(area, 0.0);

  double mean_volume = 0;  // number-weighted mean sphere volume [m^3]
  if (d.particles().size_case() == hxdem::v1::Particles::kDistribution) {
    double sum_f = 0;
    for (const auto& k : d.particles().distribution().classes()) {
      mean_volume += k.number_fraction() * std::pow(k.diameter(), 3);
      sum_f += k.number_fraction();
    }
    mean_volume = sum_f > 0 ? mean_volume / sum_f : 0;
  } else {
    mean_volume = std::pow(d.particles().diameter(), 3);
  }
  mean_volume *= std::numbers::pi / 6.0;
  if (mean_volume <= 0) return 0;
  return static_cast<int64_t>(std::llround(area * ex.depth() * kRandomPacking / mean_volume));
}

int64_t EstimateStepCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const double dt = TimeStepOfCase(d);
  if (!(dt > 0)) return 0;
  const double total = std::max(d.settle().max_time(), 0.0) + ExpectedDischargeTime(d);
  const double steps = total / dt;
  if (!std::isfinite(steps)) return 0;
  return static_cast<int64_t>(std::min(steps, 9.0e18));
}

}  // namespace hxdem::casefile
