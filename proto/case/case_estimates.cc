// Size estimates of a study, used to refuse cases that would overrun a
// machine before any work starts. They are estimates (a random fill's
// packing varies by a few per cent), not promises. The formulas are the
// engine's own (hxdem/common/bed_formulas.h): the particle estimate is the
// count the engine's fill makes.
#include <algorithm>
#include <cmath>
#include <utility>

#include "proto/case/case_estimates_internal.h"
#include "hxdem/common/bed_formulas.h"
#include "hxdem/case/case_defaults.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {
namespace {

// Number-weighted mean sphere volume [m^3]. REQUIRES: defaults applied.
double MeanSphereVolumeOfCase(const hxdem::v1::Case& d) {
  bed::MeanSphereVolume mean;
  if (d.particles().size_case() == hxdem::v1::Particles::kDistribution) {
    for (const auto& k : d.particles().distribution().classes()) mean.Add(k.diameter(), k.number_fraction());
  } else {
    mean.Add(d.particles().diameter(), 1.0);
  }
  return mean.value();
}

}  // namespace

double RayleighTimeOfCase(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const auto& m = d.materials().particle();
  const double radius = 0.5 * MinDiameter(d);
  if (radius <= 0 || m.density() <= 0 || m.shear_modulus() <= 0) return 0.0;
  return bed::RayleighTime(radius, m.density(), m.shear_modulus(), m.poisson());
}

double TimeStepOfCase(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  if (d.numerics().dt() > 0) return d.numerics().dt();
  return d.numerics().dt_fraction() * RayleighTimeOfCase(d);
}

double ExpectedDischargeTime(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const double top = d.tracer().band_case() == hxdem::v1::Tracer::kZBand ? d.tracer().z_band().z1()
                                                                          : d.exchanger().height();
  return bed::DischargeTimeEstimate(top, d.baffle().speed(), d.time_scale(), d.stop().max_physical_time());
}

// The peak of one run: replicas run one after another, so it does not grow
// with numerics.replicas (of a finished replica the runner keeps its tables
// and field grid, not its particle snapshots: server/runner/run_job.cc).
MemoryEstimate EstimatePeakMemory(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  // [bytes] per particle: state, contact history and a neighbour list of
  // some 40 entries, rounded up.
  constexpr double kPerParticle = 2048;
  const double particles = static_cast<double>(std::max<int64_t>(EstimateParticleCount(d), 0));
  const auto& a = d.analysis();
  const double z1 = a.field_z1() > 0 ? a.field_z1() : d.exchanger().height();
  const double nx = a.field_dx() > 0 ? std::ceil(d.exchanger().width() / a.field_dx()) : 0;
  const double nz = a.field_dz() > 0 ? std::ceil(std::max(z1 - a.field_z0(), 0.0) / a.field_dz()) : 0;
  const double field = nx * nz * 4 * 8;  // four double accumulators per cell
  const double discharge_physical = ExpectedDischargeTime(d) * d.time_scale();
  const double samples =
      d.output().sample_interval() > 0 ? std::ceil(discharge_physical / d.output().sample_interval()) + 1 : 1;
  const double trajectories = std::max(0, a.tracked_trajectories()) * samples * 4 * 8;
  const double snapshots = d.output().pattern_times_size() * particles * 4 * 8;
  const std::pair<double, const char*> parts[] = {
      {particles * kPerParticle, "exchanger"},
      {field, "analysis.fieldDx"},
      {trajectories, "analysis.trackedTrajectories"},
      {snapshots, "output.patternTimes"},
  };
  double total = 0;
  const char* driver = parts[0].second;
  double largest = -1;
  for (const auto& [bytes, name] : parts) {
    total += bytes;
    if (bytes > largest) largest = bytes, driver = name;
  }
  MemoryEstimate m;
  m.bytes = std::isfinite(total) ? static_cast<int64_t>(std::min(total, 9.0e18)) : int64_t{9'000'000'000'000'000'000};
  m.driver = driver;
  return m;
}

int64_t EstimateParticleCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const auto& ex = d.exchanger();
  if (ex.width() <= 0 || ex.depth() <= 0 || ex.fill_height() - d.baffle().z0() <= 0) return 0;
  return bed::FillCount(ex.width(), ex.depth(), d.baffle().z0(), ex.fill_height(),
                        bed::TubeAreaBelow(PlaceTubes(d), ex.fill_height()), MeanSphereVolumeOfCase(d));
}

double ExpectedFillTime(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  if (d.fill().mode() != hxdem::v1::FILL_MODE_POURED) return 0.0;
  return bed::PourTimeEstimate(EstimateParticleCount(d), d.exchanger().width(), d.exchanger().depth(),
                               MaxDiameter(d), MeanSphereVolumeOfCase(d), d.fill().insertion_speed());
}

int64_t AllReplicas(const hxdem::v1::Case& d, int64_t steps_per_run) {
  const int n = std::max(d.numerics().replicas(), 1);
  return static_cast<int64_t>(std::min(static_cast<double>(steps_per_run) * n, 9.0e18));
}

int64_t EstimateStepCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  return AllReplicas(d, bed::StepEstimate(ExpectedFillTime(d) + std::max(d.settle().max_time(), 0.0) +
                                              ExpectedDischargeTime(d),
                                          TimeStepOfCase(d)));
}

}  // namespace hxdem::casefile
