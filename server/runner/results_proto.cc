#include "server/runner/results_proto.h"

namespace hxdem::server {

v1::Phase PhaseToProto(Phase phase) {
  switch (phase) {
    case Phase::kQueued: return v1::PHASE_QUEUED;
    case Phase::kFilling: return v1::PHASE_FILLING;
    case Phase::kSettling: return v1::PHASE_SETTLING;
    case Phase::kDischarging: return v1::PHASE_DISCHARGING;
    case Phase::kAnalysing: return v1::PHASE_ANALYSING;
    case Phase::kWriting: return v1::PHASE_WRITING;
    case Phase::kDone: return v1::PHASE_DONE;
  }
  return v1::PHASE_UNSPECIFIED;
}

v1::Progress ProgressToProto(const Progress& p) {
  v1::Progress out;
  out.set_phase(PhaseToProto(p.phase));
  out.set_sim_time(p.sim_time);
  out.set_physical_time(p.physical_time);
  out.set_step(p.step);
  out.set_fraction(p.fraction);
  out.set_eta(p.eta_seconds);
  out.set_particle_steps_per_second(p.particle_steps_per_second);
  out.set_particles(p.particles);
  out.set_tracers_out(p.tracers_out);
  out.set_tracers_total(p.tracers_total);
  out.set_time_scale(p.time_scale);
  return out;
}

namespace {

// Every table of `r` into `out` (one run's or the pooled ones).
void TablesToProto(const StudyResult& r, const std::string& case_hash, uint64_t seed, v1::JobResults* out_ptr) {
  v1::JobResults& out = *out_ptr;

  v1::RunStatistics* s = out.mutable_stats();
  s->set_particles(r.stats.particles);
  s->set_steps(r.stats.steps);
  s->set_settle_steps(r.stats.settle_steps);
  s->set_discharge_steps(r.stats.discharge_steps);
  s->set_dt(r.stats.dt);
  s->set_rayleigh_time(r.stats.rayleigh_time);
  s->set_time_scale(r.stats.time_scale);
  s->set_settle_time(r.stats.settle_time);
  s->set_discharge_physical_time(r.stats.discharge_physical_time);
  s->set_wall_time(r.stats.wall_seconds);
  s->set_particle_steps_per_second(r.stats.particle_steps_per_second);
  s->set_threads(r.stats.threads);
  s->set_engine_version(r.stats.engine_version);
  s->set_case_hash(case_hash);
  s->set_seed(seed);

  out.set_tracers_total(r.tracers_total);
  out.set_tracers_out(r.tracers_out);
  out.set_mean_residence_time(r.mean_residence_time);
  for (const RtBin& b : r.rt_profile) {
    v1::RtBin* pb = out.add_rt_profile();
    pb->set_label(b.label);
    pb->set_x0(b.x0);
    pb->set_x1(b.x1);
    pb->set_count(b.count);
    pb->set_mean(b.mean);
    pb->set_min(b.min);
    pb->set_max(b.max);
    pb->set_ci95_low(b.ci_lo);
    pb->set_ci95_high(b.ci_hi);
    pb->set_censored(b.censored);
    pb->set_mean_censored_at_stop(b.mean_censored_at_stop);
  }
  for (const TracerResidence& t : r.tracers) {
    v1::TracerResidence* pt = out.add_tracers();
    pt->set_id(t.id);
    pt->set_x0(t.x0);
    pt->set_time(t.time);
    pt->set_rt(t.rt);
  }
  for (const RegionVelocity& g : r.regions) {
    v1::RegionVelocity* pg = out.add_regions();
    pg->set_name(g.name);
    pg->set_vx(g.vx);
    pg->set_vz(g.vz);
    pg->set_area(g.area);
    pg->set_solid_fraction(g.solid_fraction);
    pg->set_vx_std_error(g.vx_std_error);
    pg->set_vz_std_error(g.vz_std_error);
    pg->set_solid_fraction_std_error(g.solid_fraction_std_error);
    pg->set_samples(g.samples);
  }
  for (const VoidageResult& v : r.voidages) {
    v1::Voidage* pv = out.add_voidages();
    pv->set_name(v.name);
    pv->set_voidage(v.voidage);
    pv->set_std_error(v.std_error);
    pv->set_samples(v.samples);
  }
  const AveragingWindow& w = r.window;
  v1::AveragingWindow* pw = out.mutable_averaging_window();
  pw->set_requested_start(w.requested_start);
  pw->set_requested_end(w.requested_end);
  pw->set_start(w.start);
  pw->set_end(w.end);
  pw->set_shortened(w.shortened);
  pw->set_inlet_z(w.inlet_z);
  pw->set_margin(w.margin);
  pw->set_surface_below_at(w.surface_below_at);
  pw->set_surface_at_end(w.surface_at_end);
  pw->set_samples(w.samples);
  pw->set_error_batches(w.error_batches);
  pw->set_correlation_time(w.correlation_time);
  pw->set_note(w.note);
  for (const FluxCheck& f : r.flux) {
    v1::MassBalance* pf = out.add_mass_balance();
    pf->set_z(f.z);
    pf->set_measured(f.measured);
    pf->set_expected(f.expected);
    pf->set_relative_error(f.relative_error);
  }
}

}  // namespace

v1::JobResults ResultsToProto(const StudyResult& r, const std::string& job_id, const std::string& case_hash,
                              uint64_t seed) {
  v1::JobResults out;
  out.set_job_id(job_id);
  TablesToProto(r, case_hash, seed, &out);
  out.set_replica_count(1);
  return out;
}

v1::JobResults PooledResultsToProto(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                                    const std::string& job_id, const std::string& case_hash,
                                    uint64_t first_seed) {
  v1::JobResults out;
  out.set_job_id(job_id);
  TablesToProto(pooled.tables, case_hash, first_seed, &out);
  for (int i = 0; i < out.tracers_size() && i < static_cast<int>(pooled.tracer_replica.size()); ++i) {
    out.mutable_tracers(i)->set_replica(pooled.tracer_replica[static_cast<size_t>(i)]);
  }
  out.set_replica_count(static_cast<int32_t>(replicas.size()));
  for (size_t i = 0; i < replicas.size(); ++i) {
    v1::JobResults* own = out.add_replicas();
    *own = ResultsToProto(replicas[i], "", case_hash, first_seed + i);
    for (v1::TracerResidence& t : *own->mutable_tracers()) t.set_replica(static_cast<int32_t>(i));
  }
  return out;
}

}  // namespace hxdem::server
