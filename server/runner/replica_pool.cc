#include "server/runner/replica_pool.h"

#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "hxdem/analysis.h"

namespace hxdem::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The values of one member of the i-th row of a table, one per run.
template <typename Row, typename T>
std::vector<double> Across(const std::vector<StudyResult>& runs, const std::vector<Row> StudyResult::*table,
                           size_t i, T Row::*member) {
  std::vector<double> values;
  values.reserve(runs.size());
  for (const StudyResult& r : runs) values.push_back(static_cast<double>((r.*table)[i].*member));
  return values;
}

void PoolRtProfile(const std::vector<StudyResult>& runs, PooledResults* out) {
  const std::vector<RtBin>& first = runs.front().rt_profile;
  std::vector<double> edges;
  std::vector<std::string> labels;
  for (const RtBin& b : first) {
    edges.push_back(b.x0);
    labels.push_back(b.label);
  }
  if (!first.empty()) edges.push_back(first.back().x1);
  // Censored tracers (rt NaN) are counted; their RT at the stop differs
  // between replicas, so mean_censored_at_stop is combined below instead.
  std::vector<RtBin> bins = RtProfile(out->tables.tracers, edges, labels, kNaN);
  for (size_t b = 0; b < bins.size(); ++b) {
    RtBin& bin = bins[b];
    if (bin.censored == 0) {
      bin.mean_censored_at_stop = bin.mean;
      continue;
    }
    // Each replica's value is (its sum of RT + its censored x its stop RT)
    // / its tracers in the bin, so weighting by those tracers gives the
    // pooled sum over the pooled tracers.
    double weighted = 0.0;
    int64_t all = 0;
    for (const StudyResult& r : runs) {
      const RtBin& rb = r.rt_profile[b];
      const int64_t n = rb.count + rb.censored;
      if (n == 0) continue;
      weighted += static_cast<double>(n) * rb.mean_censored_at_stop;
      all += n;
    }
    bin.mean_censored_at_stop = all > 0 ? weighted / static_cast<double>(all) : kNaN;
  }
  out->tables.rt_profile = std::move(bins);
}

void PoolStats(const std::vector<StudyResult>& runs, RunStatistics* s) {
  *s = runs.front().stats;
  s->steps = s->settle_steps = s->discharge_steps = 0;
  s->settle_time = s->discharge_physical_time = s->wall_seconds = 0.0;
  double particle_steps = 0.0;
  for (const StudyResult& r : runs) {
    s->steps += r.stats.steps;
    s->settle_steps += r.stats.settle_steps;
    s->discharge_steps += r.stats.discharge_steps;
    s->settle_time += r.stats.settle_time;
    s->discharge_physical_time += r.stats.discharge_physical_time;
    s->wall_seconds += r.stats.wall_seconds;
    particle_steps += r.stats.particle_steps_per_second * r.stats.wall_seconds;
  }
  const double n = static_cast<double>(runs.size());
  s->settle_time /= n;
  s->discharge_physical_time /= n;
  s->particle_steps_per_second = s->wall_seconds > 0 ? particle_steps / s->wall_seconds : 0.0;
}

}  // namespace

MeanAndError MeanOverReplicas(const std::vector<double>& values) {
  const size_t n = values.size();
  if (n == 0) return {kNaN, kNaN};
  double sum = 0.0;
  for (double v : values) sum += v;
  const double mean = sum / static_cast<double>(n);
  if (n < 2) return {mean, kNaN};
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  const double sd = std::sqrt(squares / static_cast<double>(n - 1));
  return {mean, sd / std::sqrt(static_cast<double>(n))};
}

PooledResults PoolReplicas(const std::vector<StudyResult>& runs) {
  assert(!runs.empty());
  PooledResults out;
  out.replicas = static_cast<int>(runs.size());
  StudyResult& t = out.tables;
  PoolStats(runs, &t.stats);

  double exit_time_sum = 0.0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const StudyResult& r = runs[k];
    t.tracers_total += r.tracers_total;
    t.tracers_out += r.tracers_out;
    if (r.tracers_out > 0) exit_time_sum += r.mean_residence_time * static_cast<double>(r.tracers_out);
    t.tracers.insert(t.tracers.end(), r.tracers.begin(), r.tracers.end());
    out.tracer_replica.insert(out.tracer_replica.end(), r.tracers.size(), static_cast<int32_t>(k));
  }
  t.mean_residence_time = t.tracers_out > 0 ? exit_time_sum / static_cast<double>(t.tracers_out) : kNaN;
  PoolRtProfile(runs, &out);

  const StudyResult& first = runs.front();
  for (size_t i = 0; i < first.regions.size(); ++i) {
    RegionVelocity g = first.regions[i];
    const MeanAndError vx = MeanOverReplicas(Across(runs, &StudyResult::regions, i, &RegionVelocity::vx));
    const MeanAndError vz = MeanOverReplicas(Across(runs, &StudyResult::regions, i, &RegionVelocity::vz));
    const MeanAndError sf =
        MeanOverReplicas(Across(runs, &StudyResult::regions, i, &RegionVelocity::solid_fraction));
    g.vx = vx.mean, g.vz = vz.mean, g.solid_fraction = sf.mean;
    g.vx_std_error = vx.std_error, g.vz_std_error = vz.std_error, g.solid_fraction_std_error = sf.std_error;
    g.samples = 0;
    for (const StudyResult& r : runs) g.samples += r.regions[i].samples;
    t.regions.push_back(g);
  }
  for (size_t i = 0; i < first.voidages.size(); ++i) {
    VoidageResult v = first.voidages[i];
    const MeanAndError e = MeanOverReplicas(Across(runs, &StudyResult::voidages, i, &VoidageResult::voidage));
    v.voidage = e.mean;
    v.std_error = e.std_error;
    v.samples = 0;
    for (const StudyResult& r : runs) v.samples += r.voidages[i].samples;
    t.voidages.push_back(v);
  }
  t.window = first.window;
  for (size_t i = 0; i < first.flux.size(); ++i) {
    FluxCheck f = first.flux[i];
    f.measured = MeanOverReplicas(Across(runs, &StudyResult::flux, i, &FluxCheck::measured)).mean;
    f.expected = MeanOverReplicas(Across(runs, &StudyResult::flux, i, &FluxCheck::expected)).mean;
    f.relative_error = MeanOverReplicas(Across(runs, &StudyResult::flux, i, &FluxCheck::relative_error)).mean;
    t.flux.push_back(f);
  }
  return out;
}

bool HasTheAreasOf(const StudyResult& r, const StudyConfig& c) {
  if (r.regions.size() != c.regions.size() || r.voidages.size() != c.voidage_areas.size()) return false;
  for (size_t k = 0; k < r.regions.size(); ++k) {
    if (r.regions[k].name != c.regions[k].name) return false;
  }
  for (size_t k = 0; k < r.voidages.size(); ++k) {
    if (r.voidages[k].name != c.voidage_areas[k].name) return false;
  }
  return true;
}

}  // namespace hxdem::server
