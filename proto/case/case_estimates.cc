// Size estimates of a study, used to refuse cases that would overrun a
// machine before any work starts. They are estimates (a random fill's
// packing varies by a few per cent), not promises. The formulas are the
// engine's own (hxdem/common/bed_formulas.h): the particle estimate is the
// count the engine's fill makes.
#include <algorithm>

#include "case_estimates_internal.h"
#include "hxdem/common/bed_formulas.h"
#include "hxdem/case/case_defaults.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::casefile {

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

int64_t EstimateParticleCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  const auto& ex = d.exchanger();
  if (ex.width() <= 0 || ex.depth() <= 0 || ex.fill_height() - d.baffle().z0() <= 0) return 0;
  bed::MeanSphereVolume mean;
  if (d.particles().size_case() == hxdem::v1::Particles::kDistribution) {
    for (const auto& k : d.particles().distribution().classes()) mean.Add(k.diameter(), k.number_fraction());
  } else {
    mean.Add(d.particles().diameter(), 1.0);
  }
  return bed::FillCount(ex.width(), ex.depth(), d.baffle().z0(), ex.fill_height(),
                        bed::TubeAreaBelow(PlaceTubes(d), ex.fill_height()), mean.value());
}

int64_t EstimateStepCount(const hxdem::v1::Case& c) {
  const hxdem::v1::Case d = WithDefaults(c);
  return bed::StepEstimate(std::max(d.settle().max_time(), 0.0) + ExpectedDischargeTime(d), TimeStepOfCase(d));
}

}  // namespace hxdem::casefile
