#include "hxdem/case/case_defaults.h"

#include <algorithm>

namespace hxdem::casefile {
namespace {

using hxdem::v1::Case;

// Paper Table 1 (REPRODUCTION.md): semi-coke particles, steel walls.
void DefaultMaterial(hxdem::v1::Material* m, const char* name, double density, double shear_modulus) {
  if (m->name().empty()) m->set_name(name);
  if (!m->has_density()) m->set_density(density);
  if (!m->has_shear_modulus()) m->set_shear_modulus(shear_modulus);
  if (!m->has_poisson()) m->set_poisson(0.3);
}

void DefaultPair(hxdem::v1::PairProperties* p, double friction) {
  if (!p->has_friction()) p->set_friction(friction);
  if (!p->has_rolling_friction()) p->set_rolling_friction(0.05);
  if (!p->has_restitution()) p->set_restitution(0.5);
}

constexpr double kDefaultDiameter = 0.04;  // [m], paper: 40 mm semi-coke

}  // namespace

double MeanDiameter(const Case& c) {
  const auto& p = c.particles();
  if (p.size_case() == hxdem::v1::Particles::kDiameter) return p.diameter();
  if (p.size_case() == hxdem::v1::Particles::kDistribution) {
    double sum_fd = 0, sum_f = 0;
    for (const auto& k : p.distribution().classes()) {
      sum_fd += k.number_fraction() * k.diameter();
      sum_f += k.number_fraction();
    }
    // Normalised so that fractions not summing to 1 (reported by the
    // validator) still give a sensible mean for the other checks.
    return sum_f > 0 ? sum_fd / sum_f : 0.0;
  }
  return kDefaultDiameter;
}

double MaxDiameter(const Case& c) {
  const auto& p = c.particles();
  if (p.size_case() == hxdem::v1::Particles::kDiameter) return p.diameter();
  if (p.size_case() == hxdem::v1::Particles::kDistribution) {
    double d = 0;
    for (const auto& k : p.distribution().classes()) d = std::max(d, k.diameter());
    return d;
  }
  return kDefaultDiameter;
}

double MinDiameter(const Case& c) {
  const auto& p = c.particles();
  if (p.size_case() == hxdem::v1::Particles::kDiameter) return p.diameter();
  if (p.size_case() == hxdem::v1::Particles::kDistribution) {
    const auto& classes = p.distribution().classes();
    if (classes.empty()) return 0.0;
    double d = classes[0].diameter();
    for (const auto& k : classes) d = std::min(d, k.diameter());
    return d;
  }
  return kDefaultDiameter;
}

Case WithDefaults(const Case& in) {
  Case c = in;

  auto* mats = c.mutable_materials();
  DefaultMaterial(mats->mutable_particle(), "semi-coke", 1000.0, 1e8);
  DefaultMaterial(mats->mutable_wall(), "steel", 7800.0, 7e10);
  DefaultPair(mats->mutable_particle_particle(), 0.6);
  DefaultPair(mats->mutable_particle_wall(), 0.4);

  if (c.particles().size_case() == hxdem::v1::Particles::SIZE_NOT_SET) {
    c.mutable_particles()->set_diameter(kDefaultDiameter);
  }
  const double d_mean = MeanDiameter(c);

  auto* ex = c.mutable_exchanger();
  if (!ex->has_width()) ex->set_width(3.0);
  if (!ex->has_height()) ex->set_height(0.81);
  if (!ex->has_depth()) ex->set_depth(0.20);
  if (!ex->has_periodic_depth()) ex->set_periodic_depth(true);
  if (!ex->has_fill_height()) ex->set_fill_height(1.81);
  if (!ex->has_wall_top()) ex->set_wall_top(0.0);
  if (!ex->has_outlet_extension()) ex->set_outlet_extension(0.0);  // walls without end

  if (c.has_tube_grid() && !c.tube_grid().has_staggered()) {
    c.mutable_tube_grid()->set_staggered(false);
  }

  auto* baffle = c.mutable_baffle();
  if (!baffle->has_z0()) baffle->set_z0(0.0);
  if (!baffle->has_speed()) baffle->set_speed(6e-4);

  if (c.tracer().band_case() == hxdem::v1::Tracer::BAND_NOT_SET) {
    c.mutable_tracer()->set_thickness(d_mean);
  }

  if (!c.has_time_scale()) c.set_time_scale(1.0);

  auto* fill = c.mutable_fill();
  if (fill->mode() == hxdem::v1::FILL_MODE_UNSPECIFIED) fill->set_mode(hxdem::v1::FILL_MODE_LATTICE);
  if (!fill->has_insertion_speed()) fill->set_insertion_speed(0.5);

  auto* num = c.mutable_numerics();
  if (!num->has_dt()) num->set_dt(0.0);
  if (!num->has_dt_fraction()) num->set_dt_fraction(0.2);
  if (!num->has_force_dt()) num->set_force_dt(false);
  if (num->rolling_model() == hxdem::v1::ROLLING_MODEL_UNSPECIFIED) {
    num->set_rolling_model(hxdem::v1::ROLLING_MODEL_CDT);
  }
  if (num->restitution_mode() == hxdem::v1::RESTITUTION_MODE_UNSPECIFIED) {
    num->set_restitution_mode(hxdem::v1::RESTITUTION_MODE_ATTRACTIVE_TAIL);
  }
  if (!num->has_epsd_damping_ratio()) num->set_epsd_damping_ratio(0.3);
  if (!num->has_seed()) num->set_seed(1);
  if (!num->has_threads()) num->set_threads(0);
  if (!num->has_replicas()) num->set_replicas(1);

  auto* settle = c.mutable_settle();
  if (!settle->has_ke_per_particle()) settle->set_ke_per_particle(1e-7);
  if (!settle->has_speed_fraction()) settle->set_speed_fraction(0.5);
  if (!settle->has_max_time()) settle->set_max_time(10.0);
  if (!settle->has_check_interval()) settle->set_check_interval(0.02);

  if (!c.stop().has_max_physical_time()) c.mutable_stop()->set_max_physical_time(4000.0);
  if (!c.output().has_sample_interval()) c.mutable_output()->set_sample_interval(2.0);

  auto* an = c.mutable_analysis();
  if (!an->has_field_dx()) an->set_field_dx(0.04);
  if (!an->has_field_dz()) an->set_field_dz(0.04);
  if (!an->has_field_z0()) an->set_field_z0(0.0);
  if (!an->has_field_z1()) an->set_field_z1(0.0);
  if (an->regions().empty()) {
    // REPRODUCTION.md: BL = 2 d (0.08 m), FAR = tube radius + 1 d (0.10 m).
    if (!an->has_boundary_layer_width()) an->set_boundary_layer_width(2.0 * d_mean);
    if (!an->has_far_half_width()) {
      double r_max = 0;
      if (c.has_tube_grid()) r_max = 0.5 * c.tube_grid().diameter();
      for (const auto& t : c.tubes()) r_max = std::max(r_max, 0.5 * t.diameter());
      an->set_far_half_width(r_max + d_mean);
    }
  }
  if (!an->has_slow_cell_threshold()) an->set_slow_cell_threshold(0.1);
  if (!an->has_average_start_fraction()) an->set_average_start_fraction(0.1);
  if (!an->has_average_end_fraction()) an->set_average_end_fraction(0.9);
  if (!an->has_surface_margin()) {
    // Two mean diameters keep the loose top layers out of the exchanger; a
    // fill that stands less than four above the inlet gets half its head
    // room instead, so that the default always leaves samples to average.
    const double head_room = c.exchanger().fill_height() - c.exchanger().height();
    an->set_surface_margin(std::min(2.0 * d_mean, std::max(0.0, 0.5 * head_room)));
  }
  if (!an->has_tracked_trajectories()) an->set_tracked_trajectories(8);
  return c;
}

}  // namespace hxdem::casefile
