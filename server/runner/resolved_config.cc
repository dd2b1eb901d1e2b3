#include "server/runner/resolved_config.h"

#include <algorithm>
#include <string_view>

#include "server/runner/json_writer.h"

namespace hxdem::server {
namespace {

const char* RollingModelName(RollingModel m) {
  switch (m) {
    case RollingModel::kConstantTorque: return "constant_torque";
    case RollingModel::kConstantTorqueLiteral: return "constant_torque_literal";
    case RollingModel::kCdt: return "cdt";
    case RollingModel::kEpsd: return "epsd";
    case RollingModel::kNone: return "none";
  }
  return "unknown";
}

void WriteNumbers(JsonWriter& j, std::string_view key, const std::vector<double>& v) {
  j.Key(key).BeginArray();
  for (double x : v) j.Number(x);
  j.EndArray();
}

void WriteAreas(JsonWriter& j, std::string_view key, const std::vector<NamedArea>& areas) {
  j.Key(key).BeginArray();
  for (const NamedArea& a : areas) {
    j.BeginObject().StringField("name", a.name).Key("rects").BeginArray();
    for (const Rect& r : a.rects) {
      j.BeginObject().NumberField("x0", r.x0).NumberField("x1", r.x1).NumberField("z0", r.z0).NumberField(
          "z1", r.z1);
      j.EndObject();
    }
    j.EndArray().EndObject();
  }
  j.EndArray();
}

void WriteMaterial(JsonWriter& j, std::string_view key, const Material& m) {
  j.Key(key).BeginObject();
  j.StringField("name", m.name);
  j.NumberField("density", m.density);
  j.NumberField("shear_modulus", m.shear_modulus);
  j.NumberField("youngs_modulus", m.YoungsModulus());
  j.NumberField("poisson", m.poisson);
  j.EndObject();
}

void WritePair(JsonWriter& j, std::string_view key, const PairProperties& p) {
  j.Key(key).BeginObject();
  j.NumberField("friction", p.friction);
  j.NumberField("rolling_friction", p.rolling_friction);
  j.NumberField("restitution", p.restitution);
  j.EndObject();
}

}  // namespace

std::string ResolvedConfigJson(const StudyConfig& c, const std::vector<std::string>& area_notes) {
  const Material& particle = c.materials.material(c.particle_material);
  double rmin = 0.0;
  for (const SizeClass& s : c.sizes) rmin = rmin > 0 ? std::min(rmin, 0.5 * s.diameter) : 0.5 * s.diameter;
  // As Simulation::Prepare: dt, else dt_fraction x the smallest particle's Rayleigh time.
  const double rayleigh = rmin > 0 ? RayleighTime(particle, rmin) : 0.0;
  const double dt = c.dt > 0 ? c.dt : c.dt_fraction * rayleigh;
  std::vector<double> planes = c.flux_planes_z;
  if (planes.empty()) planes = {0.0, 0.25 * c.height, 0.5 * c.height, 0.75 * c.height};  // as RunStudy

  JsonWriter j;
  j.BeginObject();
  j.StringField("format", "hxdem-resolved-config");
  j.IntField("format_version", kResolvedConfigFormatVersion);
  j.Key("materials").BeginObject();
  WriteMaterial(j, "particle", particle);
  WriteMaterial(j, "wall", c.materials.material(c.wall_material));
  WritePair(j, "particle_particle", c.materials.pair(c.particle_material, c.particle_material));
  WritePair(j, "particle_wall", c.materials.pair(c.particle_material, c.wall_material));
  j.EndObject();
  j.Key("sizes").BeginArray();
  for (const SizeClass& s : c.sizes) {
    j.BeginObject().NumberField("diameter", s.diameter).NumberField("number_fraction", s.number_fraction);
    j.EndObject();
  }
  j.EndArray();
  j.Key("geometry").BeginObject();
  j.NumberField("width", c.width);
  j.NumberField("height", c.height);
  j.NumberField("depth", c.depth);
  j.BoolField("periodic_depth", c.periodic_depth);
  j.NumberField("fill_height", c.fill_height);
  j.NumberField("wall_top", c.wall_top);
  j.NumberField("outlet_extension", c.outlet_extension);
  j.Key("tubes").BeginArray();
  for (const TubeSpec& t : c.tubes) {
    j.BeginObject().NumberField("x", t.x).NumberField("z", t.z).NumberField("radius", t.radius).EndObject();
  }
  j.EndArray();
  j.NumberField("baffle_z0", c.baffle_z0);
  j.NumberField("baffle_speed", c.baffle_speed);
  j.NumberField("time_scale", c.time_scale);
  j.NumberField("tracer_z0", c.tracer_z0);
  j.NumberField("tracer_z1", c.tracer_z1);
  j.EndObject();
  j.Key("fill").BeginObject();
  j.StringField("mode", c.fill_mode == FillMode::kPoured ? "poured" : "lattice");
  j.NumberField("insertion_speed", c.pour_speed);
  j.EndObject();
  j.Key("numerics").BeginObject();
  j.NumberField("dt", dt);
  j.NumberField("rayleigh_time", rayleigh);
  j.NumberField("dt_fraction", c.dt > 0 ? dt / rayleigh : c.dt_fraction);
  j.StringField("rolling_model", RollingModelName(c.contact.rolling_model));
  j.StringField("restitution_mode",
                c.contact.restitution_mode == RestitutionMode::kClipped ? "clipped" : "attractive_tail");
  j.NumberField("epsd_damping_ratio", c.contact.epsd_damping_ratio);
  j.IntField("seed", static_cast<int64_t>(c.seed));
  j.NumberField("settle_ke_per_particle", c.settle_ke_per_particle);
  j.NumberField("settle_speed_limit", SettleSpeedLimit(c));
  j.NumberField("settle_max_time", c.settle_max_time);
  j.NumberField("settle_check_interval", c.settle_check_interval);
  j.NumberField("max_physical_time", c.max_physical_time);
  j.EndObject();
  j.Key("analysis").BeginObject();
  WriteNumbers(j, "rt_bin_edges", c.rt_bin_edges);
  j.Key("rt_bin_labels").BeginArray();
  for (const std::string& s : c.rt_bin_labels) j.String(s);
  j.EndArray();
  j.NumberField("average_start_fraction", c.average_start_fraction);
  j.NumberField("average_end_fraction", c.average_end_fraction);
  j.NumberField("reference_time", c.height / c.baffle_speed);
  j.NumberField("surface_margin", c.surface_margin);
  j.NumberField("sample_interval", c.sample_interval_physical);
  WriteNumbers(j, "flux_planes_z", planes);
  WriteAreas(j, "regions", c.regions);
  WriteAreas(j, "voidage_areas", c.voidage_areas);
  j.Key("area_notes").BeginArray();
  for (const std::string& n : area_notes) j.String(n);
  j.EndArray();
  j.EndObject();
  j.EndObject();
  std::string text = j.Take();
  text.push_back('\n');
  return text;
}

}  // namespace hxdem::server
