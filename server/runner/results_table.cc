#include "results_table.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace hxdem::server {
namespace {

__attribute__((format(printf, 2, 3))) void Appendf(std::string* out, const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  char buf[256];
  const int n = std::vsnprintf(buf, sizeof buf, fmt, args);
  if (n >= static_cast<int>(sizeof buf)) {  // a long name: format again at full size
    const size_t old = out->size();
    out->resize(old + static_cast<size_t>(n) + 1);
    std::vsnprintf(out->data() + old, static_cast<size_t>(n) + 1, fmt, again);
    out->resize(old + static_cast<size_t>(n));
  } else if (n > 0) {
    out->append(buf, static_cast<size_t>(n));
  }
  va_end(again);
  va_end(args);
}

// A number in a fixed-width column, or "n/a" when it is not available.
std::string Num(double v, const char* fmt) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void RtProfile(std::string* out, const StudyResult& r) {
  Appendf(out, "Residence time profile  (RT = t / t_mean; t_mean = %s s physical, K = %g)\n",
          Num(r.mean_residence_time, "%.1f").c_str(), r.stats.time_scale);
  int w = 10;  // the label column fits the longest label
  for (const RtBin& b : r.rt_profile) w = std::max(w, static_cast<int>(b.label.size()));
  Appendf(out, "  %-*s %-17s %8s %8s %15s %8s %8s %8s %9s\n", w, "bin", "x range [m]", "tracers", "RT mean",
          "95% CI", "RT min", "RT max", "in@stop", "mean@stop");
  for (const RtBin& b : r.rt_profile) {
    char range[64], ci[64];
    std::snprintf(range, sizeof range, "%.3f - %.3f", b.x0, b.x1);
    std::snprintf(ci, sizeof ci, "%s - %s", Num(b.ci_lo, "%.3f").c_str(), Num(b.ci_hi, "%.3f").c_str());
    Appendf(out, "  %-*s %-17s %8lld %8s %15s %8s %8s %8lld %9s\n", w, b.label.c_str(), range,
            static_cast<long long>(b.count), Num(b.mean, "%.3f").c_str(), ci, Num(b.min, "%.3f").c_str(),
            Num(b.max, "%.3f").c_str(), static_cast<long long>(b.censored),
            Num(b.mean_censored_at_stop, "%.3f").c_str());
  }
  Appendf(out, "  (95%% CI: bootstrap of the bin mean; in@stop: tracers still inside at the stop,\n"
               "   mean@stop: the bin mean with those counted at the stop time, a lower bound)\n");
  if (r.rt_profile.empty()) Appendf(out, "  (no bins)\n");
  Appendf(out, "  tracers out: %lld of %lld", static_cast<long long>(r.tracers_out),
          static_cast<long long>(r.tracers_total));
  if (r.tracers_out < r.tracers_total) {
    Appendf(out, "  (%lld did not leave before the time limit)",
            static_cast<long long>(r.tracers_total - r.tracers_out));
  }
  Appendf(out, "\n\n");
}

void Regions(std::string* out, const StudyResult& r) {
  if (r.regions.empty()) return;
  Appendf(out, "Region velocities  (physical, mass-weighted mean; 1e-4 m/s; vz < 0 is down)\n");
  int w = 10;
  for (const RegionVelocity& g : r.regions) w = std::max(w, static_cast<int>(g.name.size()));
  Appendf(out, "  %-*s %9s %9s %11s %10s\n", w, "region", "vx", "vz", "area [m2]", "solid frac");
  for (const RegionVelocity& g : r.regions) {
    Appendf(out, "  %-*s %9s %9s %11s %10s\n", w, g.name.c_str(), Num(g.vx * 1e4, "%.2f").c_str(),
            Num(g.vz * 1e4, "%.2f").c_str(), Num(g.area, "%.4f").c_str(),
            Num(g.solid_fraction, "%.3f").c_str());
  }
  Appendf(out, "\n");
}

void Voidages(std::string* out, const StudyResult& r) {
  if (r.voidages.empty()) return;
  Appendf(out, "Voidage  (1 - solid fraction, time-averaged; %%)\n");
  int w = 16;
  for (const VoidageResult& v : r.voidages) w = std::max(w, static_cast<int>(v.name.size()));
  Appendf(out, "  %-*s %8s %10s %8s\n", w, "area", "voidage", "std error", "samples");
  for (const VoidageResult& v : r.voidages) {
    Appendf(out, "  %-*s %8s %10s %8lld\n", w, v.name.c_str(), Num(v.voidage * 100, "%.1f").c_str(),
            Num(v.std_error * 100, "%.2f").c_str(), static_cast<long long>(v.samples));
  }
  Appendf(out, "\n");
}

void MassBalance(std::string* out, const StudyResult& r) {
  if (r.flux.empty()) return;
  Appendf(out, "Mass balance  (solids volume flux through horizontal planes, physical)\n");
  Appendf(out, "  %8s %16s %16s %9s\n", "z [m]", "measured [m3/s]", "expected [m3/s]", "error");
  for (const FluxCheck& f : r.flux) {
    Appendf(out, "  %8.3f %16s %16s %8s%%\n", f.z, Num(f.measured, "%.4e").c_str(),
            Num(f.expected, "%.4e").c_str(), Num(f.relative_error * 100, "%+.1f").c_str());
  }
  Appendf(out, "\n");
}

void Run(std::string* out, const StudyResult& r) {
  const RunStatistics& s = r.stats;
  Appendf(out, "Run  (time scale K = %g: times are simulated x K, velocities simulated / K)\n",
          s.time_scale);
  Appendf(out, "  particles %lld, steps %lld (settle %lld, discharge %lld)\n",
          static_cast<long long>(s.particles), static_cast<long long>(s.steps),
          static_cast<long long>(s.settle_steps), static_cast<long long>(s.discharge_steps));
  Appendf(out, "  dt %.3e s (Rayleigh time %.3e s)\n", s.dt, s.rayleigh_time);
  Appendf(out, "  settling %.3f s simulated, discharge %.1f s physical\n", s.settle_time,
          s.discharge_physical_time);
  Appendf(out, "  wall time %.1f s, %.3e particle-steps/s on %d thread%s, engine %s\n",
          s.wall_seconds, s.particle_steps_per_second, s.threads, s.threads == 1 ? "" : "s",
          s.engine_version.empty() ? "(unknown)" : s.engine_version.c_str());
}

}  // namespace

std::string FormatResultsTable(const StudyResult& r) {
  std::string out;
  RtProfile(&out, r);
  Regions(&out, r);
  Voidages(&out, r);
  MassBalance(&out, r);
  Run(&out, r);
  return out;
}

}  // namespace hxdem::server
