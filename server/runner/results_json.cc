#include "results_json.h"

#include <string_view>
#include <vector>

#include "json_writer.h"

namespace hxdem::server {
namespace {

// `key`: [ {write_row(row)}, ... ], one object per row.
template <typename Row, typename WriteRow>
void WriteObjectArray(JsonWriter& j, std::string_view key, const std::vector<Row>& rows,
                      WriteRow write_row) {
  j.Key(key).BeginArray();
  for (const Row& row : rows) {
    j.BeginObject();
    write_row(row);
    j.EndObject();
  }
  j.EndArray();
}

void WriteRun(JsonWriter& j, const RunStatistics& s) {
  j.Key("run").BeginObject();
  j.IntField("particles", s.particles);
  j.IntField("steps", s.steps);
  j.IntField("settle_steps", s.settle_steps);
  j.IntField("discharge_steps", s.discharge_steps);
  j.NumberField("dt_s", s.dt);
  j.NumberField("rayleigh_time_s", s.rayleigh_time);
  j.NumberField("settle_time_simulated_s", s.settle_time);
  j.NumberField("discharge_time_physical_s", s.discharge_physical_time);
  j.NumberField("wall_time_s", s.wall_seconds);
  j.NumberField("particle_steps_per_s", s.particle_steps_per_second);
  j.IntField("threads", s.threads);
  j.EndObject();
}

void WriteTracers(JsonWriter& j, const StudyResult& r) {
  j.Key("tracers").BeginObject();
  j.IntField("total", r.tracers_total);
  j.IntField("out", r.tracers_out);
  j.IntField("not_out", r.tracers_total - r.tracers_out);
  j.NumberField("mean_residence_time_s", r.mean_residence_time);
  j.EndObject();

  WriteObjectArray(j, "residence", r.tracers, [&j](const TracerResidence& t) {
    j.IntField("id", t.id);
    j.NumberField("x0_m", t.x0);
    j.NumberField("residence_time_s", t.time);
    j.NumberField("rt", t.rt);
  });

  WriteObjectArray(j, "rt_profile", r.rt_profile, [&j](const RtBin& b) {
    j.StringField("label", b.label);
    j.NumberField("x0_m", b.x0);
    j.NumberField("x1_m", b.x1);
    j.IntField("count", b.count);
    j.NumberField("rt_mean", b.mean);
    j.NumberField("rt_min", b.min);
    j.NumberField("rt_max", b.max);
    j.NumberField("rt_ci95_low", b.ci_lo);
    j.NumberField("rt_ci95_high", b.ci_hi);
    j.IntField("censored", b.censored);
    j.NumberField("rt_mean_censored_at_stop", b.mean_censored_at_stop);
  });
}

void WriteTables(JsonWriter& j, const StudyResult& r) {
  WriteObjectArray(j, "regions", r.regions, [&j](const RegionVelocity& g) {
    j.StringField("name", g.name);
    j.NumberField("vx_m_per_s", g.vx);
    j.NumberField("vz_m_per_s", g.vz);
    j.NumberField("area_m2", g.area);
    j.NumberField("solid_fraction", g.solid_fraction);
  });

  WriteObjectArray(j, "voidages", r.voidages, [&j](const VoidageResult& v) {
    j.StringField("name", v.name);
    j.NumberField("voidage", v.voidage);
    j.NumberField("voidage_std_error", v.std_error);
    j.IntField("samples", v.samples);
  });

  WriteObjectArray(j, "mass_balance", r.flux, [&j](const FluxCheck& f) {
    j.NumberField("z_m", f.z);
    j.NumberField("measured_m3_per_s", f.measured);
    j.NumberField("expected_m3_per_s", f.expected);
    j.NumberField("relative_error", f.relative_error);
  });

  const FieldGrid& g = r.field;
  j.Key("field").BeginObject();
  j.IntField("nx", g.nx);
  j.IntField("nz", g.nz);
  j.NumberField("x0_m", g.x0);
  j.NumberField("z0_m", g.z0);
  j.NumberField("dx_m", g.dx);
  j.NumberField("dz_m", g.dz);
  j.IntField("samples", g.samples);
  j.EndObject();
}

void WriteConfig(JsonWriter& j, const StudyConfig& c) {
  j.Key("config").BeginObject();
  j.NumberField("width_m", c.width);
  j.NumberField("height_m", c.height);
  j.NumberField("depth_m", c.depth);
  j.BoolField("periodic_depth", c.periodic_depth);
  j.NumberField("fill_height_m", c.fill_height);
  j.IntField("tubes", static_cast<int64_t>(c.tubes.size()));
  j.NumberField("baffle_speed_m_per_s", c.baffle_speed);
  j.NumberField("tracer_z0_m", c.tracer_z0);
  j.NumberField("tracer_z1_m", c.tracer_z1);
  j.IntField("seed", static_cast<int64_t>(c.seed));
  j.EndObject();
}

}  // namespace

std::string ResultsSummaryJson(const StudyResult& r, const StudyConfig& c,
                               const std::string& case_hash) {
  JsonWriter j;
  j.BeginObject();
  j.StringField("format", "hxdem-summary");
  j.IntField("format_version", kSummaryFormatVersion);
  j.StringField("engine_version", r.stats.engine_version);
  j.StringField("case_hash", case_hash);
  // K is stated at the top: every time and velocity below depends on it.
  j.NumberField("time_scale_K", r.stats.time_scale);
  WriteRun(j, r.stats);
  WriteTracers(j, r);
  WriteTables(j, r);
  WriteConfig(j, c);
  j.EndObject();
  std::string text = j.Take();
  text.push_back('\n');
  return text;
}

}  // namespace hxdem::server
