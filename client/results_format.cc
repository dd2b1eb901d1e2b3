#include "client/results_format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "hxdem/case/results_json.h"
#include "client/text_table.h"

namespace hxdem::cli {
namespace {

using hxdem::v1::JobResults;

// The paper reports velocities in units of 1e-4 m/s.
constexpr double kVelocityUnit = 1e-4;  // [m/s]

std::string Title(const std::string& t) { return t + "\n"; }

std::string BinLabel(const hxdem::v1::RtBin& b, int index) {
  return b.label().empty() ? "bin " + std::to_string(index + 1) : b.label();
}

// "5.82 ± 0.21": a mean and its standard error at the same precision; the
// mean alone where the error is unknown (NaN: too few samples for batches,
// or a single replica's spread). Pooled results carry the between-replica
// error in the same fields.
std::string WithError(double value, double error, int digits) {
  if (!std::isfinite(value)) return "n/a";
  return std::isfinite(error) ? FormatFixed(value, digits) + " ± " + FormatFixed(error, digits)
                              : FormatFixed(value, digits);
}

std::string RelativePercent(double fraction) {
  return std::isfinite(fraction) ? FormatFixed(100.0 * fraction, 2) + "%" : "n/a";
}

bool Pooled(const JobResults& r) { return r.replica_count() > 1; }

// Why a window is shorter than asked, from its fields (its `note` says the
// same, but repeats the window the line above already gives): the bed
// surface fell below the inlet + margin, or the discharge stopped first.
std::string WindowShortenedBy(const hxdem::v1::AveragingWindow& w) {
  // std::string("["), not "[" + a temporary: GCC 12 warns (-Wrestrict, a
  // false positive) on const char* + std::string&&.
  const std::string requested =
      std::string("[") + FormatFixed(w.requested_start(), 1) + ", " + FormatFixed(w.requested_end(), 1) + "] s";
  const std::string level = FormatFixed(w.inlet_z() + w.margin(), 3);
  const bool by_surface = std::isfinite(w.surface_below_at()) && w.surface_below_at() <= w.end();
  if (by_surface && w.samples() == 0) {
    return "empty (requested " + requested + "): the bed surface lay below inlet + margin (" + level + " m) at " +
           FormatFixed(w.surface_below_at(), 1) + " s, before the requested start";
  }
  if (by_surface) {
    return "shortened from the requested " + requested + ": the bed surface fell below inlet + margin (" + level +
           " m) at " + FormatFixed(w.surface_below_at(), 1) + " s";
  }
  return "shortened from the requested " + requested + ": the discharge ended at " + FormatFixed(w.end(), 1) + " s";
}

// One row per replica: its seed and the numbers whose scatter the pooled
// errors summarise.
std::string ReplicaTable(const JobResults& r) {
  std::vector<std::string> head = {"replica", "seed", "tracers out", "mean time [s]"};
  const JobResults& first = r.replicas(0);
  for (const auto& g : first.regions()) head.push_back(g.name() + " vz");
  for (const auto& v : first.voidages()) head.push_back(v.name() + " voidage");
  head.push_back("window [s]");
  head.push_back("wall [s]");
  TextTable t(head);
  for (int i = 0; i < r.replicas_size(); ++i) {
    const JobResults& x = r.replicas(i);
    std::vector<std::string> row = {std::to_string(i), std::to_string(x.stats().seed()),
                                    std::to_string(x.tracers_out()) + "/" + std::to_string(x.tracers_total()),
                                    FormatFixed(x.mean_residence_time(), 1)};
    for (const auto& g : x.regions()) row.push_back(FormatFixed(g.vz() / kVelocityUnit, 2));
    for (const auto& v : x.voidages()) row.push_back(FormatFixed(100.0 * v.voidage(), 1) + "%");
    row.push_back(x.has_averaging_window() ? FormatFixed(x.averaging_window().start(), 0) + "-" +
                                                 FormatFixed(x.averaging_window().end(), 0)
                                           : "");
    row.push_back(FormatFixed(x.stats().wall_time(), 1));
    row.resize(head.size());
    t.AddRow(row);
  }
  return t.Render();
}

}  // namespace

std::string FormatResultsTable(const JobResults& r) {
  std::string out;
  out += r.job_id().empty() ? std::string("Results") : "Results of job " + r.job_id();
  if (!r.stats().case_hash().empty()) out += " (case " + r.stats().case_hash() + ")";
  const bool pooled = Pooled(r);
  if (pooled) {
    out += "\npooled over " + std::to_string(r.replica_count()) + " replicas (seeds " +
           std::to_string(r.stats().seed()) + " to " + std::to_string(r.stats().seed() + r.replica_count() - 1) +
           "): tracers together; regions and voidages the replicas' mean ± between-replica standard error";
  }
  out += "\n\n";

  out += Title("Residence time: mean " + FormatFixed(r.mean_residence_time(), 1) + " s physical (K = " +
               FormatSignificant(r.stats().time_scale(), 6) + "), " + std::to_string(r.tracers_out()) + "/" +
               std::to_string(r.tracers_total()) + " tracers out; RT = t / mean");
  TextTable rt({"bin", "x0 [m]", "x1 [m]", "tracers", "mean RT", "95% CI", "min RT", "max RT", "in at stop",
               "mean with them"});
  for (int i = 0; i < r.rt_profile_size(); ++i) {
    const auto& b = r.rt_profile(i);
    rt.AddRow({BinLabel(b, i), FormatFixed(b.x0(), 3), FormatFixed(b.x1(), 3), std::to_string(b.count()),
               FormatFixed(b.mean(), 3), FormatFixed(b.ci95_low(), 3) + " - " + FormatFixed(b.ci95_high(), 3),
               FormatFixed(b.min(), 3), FormatFixed(b.max(), 3), std::to_string(b.censored()),
               FormatFixed(b.mean_censored_at_stop(), 3)});
  }
  out += rt.empty() ? "(no RT profile)\n" : rt.Render();
  if (r.tracers_out() < r.tracers_total()) {
    out += std::to_string(r.tracers_total() - r.tracers_out()) + " tracers did not leave before the time limit\n";
  }
  out += '\n';

  if (r.has_averaging_window()) {
    // The window the four tables below average over; a reader must see when
    // it is shorter than asked (the bed surface fell into the exchanger).
    const auto& w = r.averaging_window();
    out += "Averaging window (regions, voidage, fields, mass balance" +
           std::string(pooled ? "; replica 0's, each replica's in the Replicas table" : "") + "): [" +
           FormatFixed(w.start(), 1) + ", " + FormatFixed(w.end(), 1) + "] s physical, " +
           std::to_string(w.samples()) + " samples";
    out += w.shortened() ? "\n  " + WindowShortenedBy(w) + "\n" : " (as requested)\n";
    if (pooled) {
      // One run's batch rule does not apply to the pooled errors.
      out += "Errors (±): between-replica standard errors s / sqrt(" + std::to_string(r.replica_count()) +
             "), each replica's batch-means errors in its own results\n";
    } else if (w.has_error_batches()) {
      out += w.error_batches() >= 2
               ? "Errors (±): standard errors from " + std::to_string(w.error_batches()) +
                     " batch means, batches at least " + FormatFixed(w.correlation_time(), 1) +
                     " s (the bed moving one diameter)\n"
               : "Errors: none, the window holds fewer than 2 batches of " +
                     FormatFixed(w.correlation_time(), 1) + " s\n";
    }
    out += '\n';
  }

  if (r.area_notes_size() > 0) {
    // Why a default region or area is missing from the tables below, or
    // smaller than its rule (cut at a wall): said beside them, not only in
    // the docs.
    out += "Left out of the default areas:\n";
    for (const std::string& n : r.area_notes()) out += "  " + n + "\n";
    out += '\n';
  }
  out += Title("Region velocities (physical, 1e-4 m/s; vz < 0 is downward)");
  TextTable reg({"region", "vx", "vz", "solid fraction", "area [m^2]"});
  for (const auto& g : r.regions()) {
    // Results written before the errors existed have none: the mean alone.
    const double nan = std::nan("");
    reg.AddRow({g.name(),
                WithError(g.vx() / kVelocityUnit, g.has_vx_std_error() ? g.vx_std_error() / kVelocityUnit : nan, 2),
                WithError(g.vz() / kVelocityUnit, g.has_vz_std_error() ? g.vz_std_error() / kVelocityUnit : nan, 2),
                WithError(g.solid_fraction(), g.has_solid_fraction_std_error() ? g.solid_fraction_std_error() : nan, 3),
                FormatFixed(g.area(), 4)});
  }
  out += reg.empty() ? "(no regions)\n" : reg.Render();
  out += '\n';

  out += Title(pooled ? "Voidage (time-averaged, %; std error between replicas)" : "Voidage (time-averaged, %)");
  TextTable vo({"area", "voidage", "std error", "samples"});
  for (const auto& v : r.voidages()) {
    vo.AddRow({v.name(), FormatFixed(100.0 * v.voidage(), 1) + "%", FormatFixed(100.0 * v.std_error(), 2) + "%",
               std::to_string(v.samples())});
  }
  out += vo.empty() ? "(no voidage areas)\n" : vo.Render();
  out += '\n';

  out += Title("Mass balance (solids volume flux through horizontal planes, physical)");
  TextTable mb({"z [m]", "measured [m^3/s]", "expected [m^3/s]", "error"});
  for (const auto& m : r.mass_balance()) {
    char measured[32], expected[32];
    std::snprintf(measured, sizeof measured, "%.4e", m.measured());
    std::snprintf(expected, sizeof expected, "%.4e", m.expected());
    mb.AddRow({FormatFixed(m.z(), 3), measured, expected, RelativePercent(m.relative_error())});
  }
  out += mb.empty() ? "(no flux planes)\n" : mb.Render();
  out += '\n';

  if (pooled && r.replicas_size() > 0) {
    out += Title("Replicas (each run on its own; vz 1e-4 m/s)");
    out += ReplicaTable(r);
    out += '\n';
  }

  const auto& s = r.stats();
  out += Title(pooled ? "Run statistics (steps and wall time summed over the replicas)" : "Run statistics");
  TextTable st({"quantity", "value"});
  st.AddRow({"particles", std::to_string(s.particles())});
  st.AddRow({"time scale K [-]", FormatSignificant(s.time_scale(), 6)});
  st.AddRow({"time step dt [s]", FormatSignificant(s.dt(), 4)});
  st.AddRow({"Rayleigh time [s]", FormatSignificant(s.rayleigh_time(), 4)});
  st.AddRow({"steps (settle + discharge)", std::to_string(s.steps()) + " (" + std::to_string(s.settle_steps()) +
                                                " + " + std::to_string(s.discharge_steps()) + ")"});
  st.AddRow({"settle time [s simulated]", FormatFixed(s.settle_time(), 3)});
  st.AddRow({"discharge time [s physical]", FormatFixed(s.discharge_physical_time(), 1)});
  st.AddRow({"wall time [s]", FormatFixed(s.wall_time(), 1)});
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.3e", s.particle_steps_per_second());
  st.AddRow({"particle-steps per second", rate});
  st.AddRow({"threads", std::to_string(s.threads())});
  st.AddRow({"replicas", std::to_string(std::max(r.replica_count(), 1))});
  if (!s.engine_version().empty()) st.AddRow({"engine", s.engine_version()});
  if (r.has_artifact()) {
    st.AddRow({"artifact", r.artifact().filename() + " (" + std::to_string(r.artifact().size()) + " bytes)"});
  }
  out += st.Render();
  return out;
}

std::string FormatResultsCsv(const JobResults& r) {
  std::string out = CsvLine({"section", "item", "quantity", "value", "unit"});
  auto row = [&out](const std::string& section, const std::string& item, const std::string& quantity,
                    const std::string& value, const std::string& unit) {
    out += CsvLine({section, item, quantity, value, unit});
  };
  auto num = [](double v) { return FormatExact(v); };
  auto integer = [](int64_t v) { return std::to_string(v); };

  row("summary", "", "mean_residence_time", num(r.mean_residence_time()), "s");
  row("summary", "", "tracers_total", integer(r.tracers_total()), "");
  row("summary", "", "tracers_out", integer(r.tracers_out()), "");
  row("summary", "", "replica_count", integer(std::max(r.replica_count(), 1)), "");
  for (int i = 0; i < r.rt_profile_size(); ++i) {
    const auto& b = r.rt_profile(i);
    const std::string item = BinLabel(b, i);
    row("rt_profile", item, "x0", num(b.x0()), "m");
    row("rt_profile", item, "x1", num(b.x1()), "m");
    row("rt_profile", item, "count", integer(b.count()), "");
    row("rt_profile", item, "mean_rt", num(b.mean()), "");
    row("rt_profile", item, "min_rt", num(b.min()), "");
    row("rt_profile", item, "max_rt", num(b.max()), "");
    row("rt_profile", item, "mean_rt_ci95_low", num(b.ci95_low()), "");
    row("rt_profile", item, "mean_rt_ci95_high", num(b.ci95_high()), "");
    row("rt_profile", item, "censored", integer(b.censored()), "");
    row("rt_profile", item, "mean_rt_censored_at_stop", num(b.mean_censored_at_stop()), "");
  }
  if (r.has_averaging_window()) {
    const auto& w = r.averaging_window();
    row("averaging_window", "", "requested_start", num(w.requested_start()), "s");
    row("averaging_window", "", "requested_end", num(w.requested_end()), "s");
    row("averaging_window", "", "start", num(w.start()), "s");
    row("averaging_window", "", "end", num(w.end()), "s");
    row("averaging_window", "", "shortened", integer(w.shortened() ? 1 : 0), "");
    row("averaging_window", "", "surface_below_at", num(w.surface_below_at()), "s");
    row("averaging_window", "", "samples", integer(w.samples()), "");
    if (w.has_error_batches()) row("averaging_window", "", "error_batches", integer(w.error_batches()), "");
    row("averaging_window", "", "correlation_time", num(w.correlation_time()), "s");
  }
  for (const auto& g : r.regions()) {
    row("region", g.name(), "vx", num(g.vx()), "m/s");
    row("region", g.name(), "vz", num(g.vz()), "m/s");
    row("region", g.name(), "solid_fraction", num(g.solid_fraction()), "");
    if (g.has_vx_std_error()) row("region", g.name(), "vx_std_error", num(g.vx_std_error()), "m/s");
    if (g.has_vz_std_error()) row("region", g.name(), "vz_std_error", num(g.vz_std_error()), "m/s");
    if (g.has_solid_fraction_std_error()) {
      row("region", g.name(), "solid_fraction_std_error", num(g.solid_fraction_std_error()), "");
    }
    row("region", g.name(), "samples", integer(g.samples()), "");
    row("region", g.name(), "area", num(g.area()), "m^2");
  }
  for (const auto& v : r.voidages()) {
    row("voidage", v.name(), "voidage", num(v.voidage()), "");
    row("voidage", v.name(), "std_error", num(v.std_error()), "");
    row("voidage", v.name(), "samples", integer(v.samples()), "");
  }
  for (int i = 0; i < r.mass_balance_size(); ++i) {
    const auto& m = r.mass_balance(i);
    const std::string item = "z=" + num(m.z());
    row("mass_balance", item, "z", num(m.z()), "m");
    row("mass_balance", item, "measured", num(m.measured()), "m^3/s");
    row("mass_balance", item, "expected", num(m.expected()), "m^3/s");
    row("mass_balance", item, "relative_error", num(m.relative_error()), "");
  }
  const auto& s = r.stats();
  row("stats", "", "particles", integer(s.particles()), "");
  row("stats", "", "steps", integer(s.steps()), "");
  row("stats", "", "settle_steps", integer(s.settle_steps()), "");
  row("stats", "", "discharge_steps", integer(s.discharge_steps()), "");
  row("stats", "", "dt", num(s.dt()), "s");
  row("stats", "", "rayleigh_time", num(s.rayleigh_time()), "s");
  row("stats", "", "time_scale", num(s.time_scale()), "");
  row("stats", "", "settle_time", num(s.settle_time()), "s");
  row("stats", "", "discharge_physical_time", num(s.discharge_physical_time()), "s");
  row("stats", "", "wall_time", num(s.wall_time()), "s");
  row("stats", "", "particle_steps_per_second", num(s.particle_steps_per_second()), "1/s");
  row("stats", "", "threads", integer(s.threads()), "");
  row("stats", "", "seed", std::to_string(s.seed()), "");
  for (int i = 0; Pooled(r) && i < r.replicas_size(); ++i) {
    const JobResults& x = r.replicas(i);
    const std::string item = std::to_string(i);
    row("replica", item, "seed", std::to_string(x.stats().seed()), "");
    row("replica", item, "tracers_out", integer(x.tracers_out()), "");
    row("replica", item, "mean_residence_time", num(x.mean_residence_time()), "s");
    for (const auto& g : x.regions()) {
      row("replica", item, g.name() + ".vx", num(g.vx()), "m/s");
      row("replica", item, g.name() + ".vz", num(g.vz()), "m/s");
      row("replica", item, g.name() + ".solid_fraction", num(g.solid_fraction()), "");
    }
    for (const auto& v : x.voidages()) row("replica", item, v.name() + ".voidage", num(v.voidage()), "");
    row("replica", item, "wall_time", num(x.stats().wall_time()), "s");
  }
  return out;
}

std::string FormatResultsJson(const JobResults& r) { return casefile::JobResultsToJson(r); }

}  // namespace hxdem::cli
