#include "server/runner/study_from_case.h"

#include <vector>

#include "hxdem/case/case_defaults.h"
#include "hxdem/case/tube_layout.h"

namespace hxdem::server {
namespace {

using hxdem::v1::Case;

// A repeated proto field as a std::vector of its elements.
template <typename Repeated>
auto ToVector(const Repeated& field) {
  return std::vector<typename Repeated::value_type>(field.begin(), field.end());
}

Material ToMaterial(const hxdem::v1::Material& m) {
  Material out;
  out.name = m.name();
  out.density = m.density();
  out.shear_modulus = m.shear_modulus();
  out.poisson = m.poisson();
  return out;
}

PairProperties ToPair(const hxdem::v1::PairProperties& p) {
  PairProperties out;
  out.friction = p.friction();
  out.rolling_friction = p.rolling_friction();
  out.restitution = p.restitution();
  return out;
}

std::vector<NamedArea> ToAreas(const google::protobuf::RepeatedPtrField<hxdem::v1::NamedArea>& areas) {
  std::vector<NamedArea> out;
  out.reserve(areas.size());
  for (const auto& a : areas) {
    NamedArea area;
    area.name = a.name();
    for (const auto& r : a.rects()) area.rects.push_back(Rect{r.x0(), r.x1(), r.z0(), r.z1()});
    out.push_back(std::move(area));
  }
  return out;
}

RollingModel ToRollingModel(hxdem::v1::RollingModel m) {
  switch (m) {
    case hxdem::v1::ROLLING_MODEL_EPSD:
      return RollingModel::kEpsd;
    case hxdem::v1::ROLLING_MODEL_NONE:
      return RollingModel::kNone;
    case hxdem::v1::ROLLING_MODEL_CONSTANT_TORQUE_LITERAL:
      return RollingModel::kConstantTorqueLiteral;
    case hxdem::v1::ROLLING_MODEL_CDT:
      return RollingModel::kCdt;
    default:  // CONSTANT_TORQUE; UNSPECIFIED cannot occur after WithDefaults
      return RollingModel::kConstantTorque;
  }
}

RestitutionMode ToRestitutionMode(hxdem::v1::RestitutionMode m) {
  return m == hxdem::v1::RESTITUTION_MODE_CLIPPED ? RestitutionMode::kClipped
                                                  : RestitutionMode::kAttractiveTail;
}

}  // namespace

StudyConfig StudyConfigFromCase(const Case& input, std::vector<std::string>* area_notes) {
  const Case c = casefile::WithDefaults(input);
  StudyConfig s;

  // Materials: the study uses one particle and one wall material. The
  // wall-wall pair never touches (walls do not collide) and keeps the table's
  // default.
  MaterialTable table;
  s.particle_material = table.Add(ToMaterial(c.materials().particle()));
  s.wall_material = table.Add(ToMaterial(c.materials().wall()));
  table.SetPair(s.particle_material, s.particle_material, ToPair(c.materials().particle_particle()));
  table.SetPair(s.particle_material, s.wall_material, ToPair(c.materials().particle_wall()));
  s.materials = table;

  s.sizes.clear();
  if (c.particles().size_case() == hxdem::v1::Particles::kDistribution) {
    for (const auto& k : c.particles().distribution().classes()) {
      s.sizes.push_back(SizeClass{k.diameter(), k.number_fraction()});
    }
  } else {
    s.sizes.push_back(SizeClass{c.particles().diameter(), 1.0});
  }

  const auto& ex = c.exchanger();
  s.width = ex.width();
  s.height = ex.height();
  s.depth = ex.depth();
  s.periodic_depth = ex.periodic_depth();
  s.fill_height = ex.fill_height();
  s.wall_top = ex.wall_top();
  s.outlet_extension = ex.outlet_extension();
  for (const auto& t : casefile::PlaceTubes(c)) s.tubes.push_back(TubeSpec{t.x, t.z, t.radius});

  s.baffle_z0 = c.baffle().z0();
  s.baffle_speed = c.baffle().speed();
  s.time_scale = c.time_scale();

  if (c.tracer().band_case() == hxdem::v1::Tracer::kZBand) {
    s.tracer_z0 = c.tracer().z_band().z0();
    s.tracer_z1 = c.tracer().z_band().z1();
  } else {  // thickness below the inlet
    s.tracer_z0 = ex.height() - c.tracer().thickness();
    s.tracer_z1 = ex.height();
  }

  s.fill_mode = c.fill().mode() == hxdem::v1::FILL_MODE_POURED ? FillMode::kPoured : FillMode::kLattice;
  s.pour_speed = c.fill().insertion_speed();

  const auto& num = c.numerics();
  s.dt = num.dt();
  s.dt_fraction = num.dt_fraction();
  s.force_dt = num.force_dt();
  s.contact.rolling_model = ToRollingModel(num.rolling_model());
  s.contact.restitution_mode = ToRestitutionMode(num.restitution_mode());
  s.contact.epsd_damping_ratio = num.epsd_damping_ratio();
  s.seed = num.seed();
  s.threads = num.threads();

  s.settle_ke_per_particle = c.settle().ke_per_particle();
  s.settle_speed_fraction = c.settle().speed_fraction();
  s.settle_max_speed = c.settle().has_max_speed() ? c.settle().max_speed() : 0.0;
  s.settle_max_time = c.settle().max_time();
  s.settle_check_interval = c.settle().check_interval();
  s.max_physical_time = c.stop().max_physical_time();

  s.sample_interval_physical = c.output().sample_interval();
  s.pattern_times_physical = ToVector(c.output().pattern_times());

  const auto& an = c.analysis();
  s.rt_bin_edges = ToVector(an.rt_bin_edges());
  s.rt_bin_labels = ToVector(an.rt_bin_labels());
  s.field_dx = an.field_dx();
  s.field_dz = an.field_dz();
  s.field_z0 = an.field_z0();
  s.field_z1 = an.field_z1();
  s.average_start_fraction = an.average_start_fraction();
  s.average_end_fraction = an.average_end_fraction();
  s.surface_margin = an.surface_margin();
  s.slow_cell_threshold = an.slow_cell_threshold();
  s.tracked_particles = an.tracked_trajectories();
  s.flux_planes_z = ToVector(an.flux_planes_z());

  // Default areas are derived from the geometry, so they come last.
  s.regions = an.regions().empty()
                  ? DefaultRegions(s, an.boundary_layer_width(), an.far_half_width(), area_notes)
                  : ToAreas(an.regions());
  s.voidage_areas =
      an.voidage_areas().empty() ? DefaultVoidageAreas(s, area_notes) : ToAreas(an.voidage_areas());
  return s;
}

}  // namespace hxdem::server
