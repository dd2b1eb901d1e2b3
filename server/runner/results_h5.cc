#include "server/runner/results_h5.h"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <memory>
#include <vector>

#include "server/runner/atomic_file.h"
#include "server/runner/h5_writer.h"
#include "server/runner/replica_pool.h"
#include "server/runner/tracer_frames.h"

namespace hxdem::server {
namespace {

constexpr const char* kMetre = "m";
constexpr const char* kSecond = "s";
constexpr const char* kSpeed = "m/s";
constexpr const char* kOne = "1";      // dimensionless, counts and identifiers
constexpr const char* kText = "n/a";   // names and labels

// One member of every row: the result tables are arrays of structs, the file
// stores one dataset per column.
template <typename Row, typename T>
std::vector<T> Column(const std::vector<Row>& rows, T Row::*member) {
  std::vector<T> column;
  column.reserve(rows.size());
  for (const Row& row : rows) column.push_back(row.*member);
  return column;
}

// Inconsistent parallel arrays would write a file whose datasets disagree;
// refuse before creating anything.
Status CheckShapes(const StudyResult& r) {
  const FieldGrid& g = r.field;
  const size_t cells = static_cast<size_t>(std::max(g.nx, 0)) * std::max(g.nz, 0);
  auto check = [&](size_t n, const char* name) -> Status {
    if (n != 0 && n != cells) {
      return Status::InvalidArgument("result field '" + std::string(name) + "' has " +
                                     std::to_string(n) + " cells but the grid is nx x nz = " +
                                     std::to_string(cells) + " (engine bug: report it)");
    }
    return Status::Ok();
  };
  const std::pair<size_t, const char*> fields[] = {
      {g.vx.size(), "vx"},
      {g.vz.size(), "vz"},
      {g.solid_fraction.size(), "solid_fraction"},
      {g.slow_cell.size(), "slow_cell"}};
  for (const auto& [n, name] : fields) {
    Status s = check(n, name);
    if (!s.ok()) return s;
  }
  const FinalParticles& f = r.final_state;
  const size_t n = f.id.size();
  if (f.position.size() != n || f.velocity.size() != n || f.radius.size() != n ||
      (!f.tags.empty() && f.tags.size() != n)) {
    return Status::InvalidArgument(
        "final particle arrays differ in length (id " + std::to_string(n) + ", position " +
        std::to_string(f.position.size()) + ", velocity " + std::to_string(f.velocity.size()) +
        ", radius " + std::to_string(f.radius.size()) + ", tags " +
        std::to_string(f.tags.size()) + ") (engine bug: report it)");
  }
  const FluxSeries& fs = r.flux_series;
  if (fs.measured.size() != fs.time.size() * r.flux.size() ||
      fs.expected.size() != fs.time.size()) {
    return Status::InvalidArgument(
        "flux series has " + std::to_string(fs.time.size()) + " windows, " +
        std::to_string(fs.measured.size()) + " measured values for " +
        std::to_string(r.flux.size()) + " planes and " + std::to_string(fs.expected.size()) +
        " expected values (engine bug: report it)");
  }
  for (const Trajectory& t : r.trajectories) {
    if (t.physical_time.size() != t.positions.size()) {
      return Status::InvalidArgument("trajectory of tracer " + std::to_string(t.id) + " has " +
                                     std::to_string(t.physical_time.size()) + " times but " +
                                     std::to_string(t.positions.size()) +
                                     " positions (engine bug: report it)");
    }
  }
  return Status::Ok();
}

void WriteRoot(H5Writer& w, const StudyResult& r, const std::string& case_json,
               const std::string& case_hash) {
  w.Attr("/", "format", "hxdem-results");
  w.Attr("/", "format_version", static_cast<int64_t>(kResultsFormatVersion));
  w.Attr("/", "engine_version", r.stats.engine_version);
  w.Attr("/", "case_hash", case_hash);
  w.Attr("/", "case_json", case_json);
  w.Attr("/", "time_scale", r.stats.time_scale);
}

// H5MD 1.1 metadata, so H5MD-aware tools recognise the particle groups.
void WriteH5md(H5Writer& w, const StudyResult& r) {
  w.Group("/h5md");
  w.Attr("/h5md", "version", std::vector<int32_t>{1, 1});
  w.Group("/h5md/author");
  w.Attr("/h5md/author", "name", "hxdem");
  w.Group("/h5md/creator");
  w.Attr("/h5md/creator", "name", "hxdem");
  w.Attr("/h5md/creator", "version", r.stats.engine_version);
}

void WriteBox(H5Writer& w, const std::string& group, const StudyConfig& c) {
  const std::string box = group + "/box";
  w.Group(box);
  w.Attr(box, "dimension", static_cast<int64_t>(3));
  w.Attr(box, "boundary", std::vector<std::string>{
                              "none", c.periodic_depth ? "periodic" : "none", "none"});
  w.Doubles(box + "/edges", std::vector<double>{c.width, c.depth, c.height}, kMetre);
}

void WriteTracers(H5Writer& w, const StudyResult& r, const StudyConfig& c) {
  const TracerFrames frames = BuildTracerFrames(r.patterns);
  const std::string g = "/particles/tracers";
  w.Group(g);
  w.Attr(g, "time_scale", r.stats.time_scale);
  WriteBox(w, g, c);
  w.Int64s(g + "/id", frames.ids, kOne);
  std::vector<int64_t> steps(frames.frames());
  for (size_t i = 0; i < steps.size(); ++i) steps[i] = static_cast<int64_t>(i);
  w.Int64s(g + "/position/step", steps, kOne);
  w.Doubles(g + "/position/time", frames.times, kSecond);
  w.Doubles(g + "/position/value", {frames.frames(), frames.ids.size(), 3},
            frames.positions.data(), kMetre);
  // The engine records every tracer in every snapshot, including those that
  // have left (then z < 0; /particles/final tags them), so NaN marks only a
  // tracer absent from a snapshot.
  w.Attr(g + "/position/value", "missing", "NaN where a tracer is absent from a snapshot; tracers that have left are kept, at z < 0");
}

// Every particle at the snapshot times, for the flow-pattern figure and
// ParaView (bulk and tracers together; ids are 0..n-1 in the engine's id
// order), with a tracer flag per particle.
void WriteBed(H5Writer& w, const StudyResult& r, const StudyConfig& c) {
  const std::string g = "/particles/bed";
  w.Group(g);
  w.Attr(g, "time_scale", r.stats.time_scale);
  WriteBox(w, g, c);
  size_t n = 0;
  for (const PatternSnapshot& s : r.patterns) n = std::max(n, s.bed_positions.size());
  const size_t frames = r.patterns.size();
  std::vector<int64_t> ids(n), steps(frames);
  std::vector<int32_t> tracer(n, 0);
  std::vector<double> times;
  std::vector<double> positions(frames * n * 3, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> velocities(frames * n * 3, std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < n; ++i) ids[i] = static_cast<int64_t>(i);
  for (size_t f = 0; f < frames; ++f) {
    const PatternSnapshot& s = r.patterns[f];
    steps[f] = static_cast<int64_t>(f);
    times.push_back(s.physical_time);
    for (int64_t id : s.ids) {
      if (id >= 0 && static_cast<size_t>(id) < n) tracer[static_cast<size_t>(id)] = 1;
    }
    const auto at = static_cast<std::ptrdiff_t>(f * n * 3);
    const std::vector<double> x = Flatten(s.bed_positions), v = Flatten(s.bed_velocities);
    std::copy(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(std::min(x.size(), n * 3)),
              positions.begin() + at);
    std::copy(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(std::min(v.size(), n * 3)),
              velocities.begin() + at);
  }
  w.Int64s(g + "/id", ids, kOne);
  w.Int32s(g + "/tracer", {n}, tracer.data(), kOne);
  w.Attr(g + "/tracer", "meaning", "1 for a particle of the tracer layer, else 0");
  for (const char* part : {"position", "velocity"}) {
    const std::string q = g + "/" + part;
    w.Int64s(q + "/step", steps, kOne);
    w.Doubles(q + "/time", times, kSecond);
    w.Doubles(q + "/value", {frames, n, 3}, (part[0] == 'p' ? positions : velocities).data(),
              part[0] == 'p' ? kMetre : kSpeed);
  }
}

// Named areas as one list of rectangles, each pointing at its name.
void WriteAreas(H5Writer& w, const std::string& g, const std::vector<NamedArea>& areas) {
  std::vector<std::string> names;
  std::vector<int64_t> owner;
  std::vector<double> rects;
  for (size_t a = 0; a < areas.size(); ++a) {
    names.push_back(areas[a].name);
    for (const Rect& rc : areas[a].rects) {
      owner.push_back(static_cast<int64_t>(a));
      rects.insert(rects.end(), {rc.x0, rc.x1, rc.z0, rc.z1});
    }
  }
  w.Strings(g + "/name", names, kText);
  w.Int64s(g + "/owner", owner, kOne);
  w.Doubles(g + "/rects", {owner.size(), 4}, rects.data(), kMetre);
}

// What a figure needs to draw the exchanger to scale and outline the areas.
void WriteGeometry(H5Writer& w, const StudyConfig& c, const std::vector<std::string>& area_notes) {
  const std::string g = "/geometry";
  w.Group(g);
  w.Attr(g, "width", c.width);
  w.Attr(g, "height", c.height);
  w.Attr(g, "depth", c.depth);
  w.Attr(g, "baffle_z0", c.baffle_z0);
  w.Attr(g, "slow_cell_threshold", c.slow_cell_threshold);
  w.Attr(g, "units", "width, height, depth, baffle_z0 m; slow_cell_threshold dimensionless");
  w.Doubles(g + "/tubes/x", Column(c.tubes, &TubeSpec::x), kMetre);
  w.Doubles(g + "/tubes/z", Column(c.tubes, &TubeSpec::z), kMetre);
  w.Doubles(g + "/tubes/radius", Column(c.tubes, &TubeSpec::radius), kMetre);
  WriteAreas(w, g + "/regions", c.regions);
  WriteAreas(w, g + "/voidage_areas", c.voidage_areas);
  if (!area_notes.empty()) w.Strings(g + "/area_notes", area_notes, kText);
}

void WriteFinal(H5Writer& w, const StudyResult& r, const StudyConfig& c) {
  const FinalParticles& f = r.final_state;
  const std::string g = "/particles/final";
  w.Group(g);
  w.Attr(g, "time_scale", r.stats.time_scale);
  WriteBox(w, g, c);
  const hsize_t n = f.id.size();
  w.Doubles(g + "/position", {n, 3}, Flatten(f.position).data(), kMetre);
  w.Doubles(g + "/velocity", {n, 3}, Flatten(f.velocity).data(), kSpeed);
  w.Doubles(g + "/radius", f.radius, kMetre);
  w.Int64s(g + "/id", f.id, kOne);
  const std::vector<uint32_t> tags = f.tags.empty() ? std::vector<uint32_t>(n, 0) : f.tags;
  w.UInt32s(g + "/tags", {n}, tags.data(), kOne);
}

// The result tables go under `at` ("" for the file's root, "/replicas/2"
// for a replica's own).
void WriteObservables(H5Writer& w, const StudyResult& r, const std::string& at = "") {
  const std::string g = at + "/observables";
  w.Group(g);
  w.Attr(g, "time_scale", r.stats.time_scale);
  w.Attr(g, "mean_residence_time", r.mean_residence_time);
  w.Attr(g, "tracers_total", r.tracers_total);
  w.Attr(g, "tracers_out", r.tracers_out);

  const std::string res = g + "/residence";
  w.Int64s(res + "/id", Column(r.tracers, &TracerResidence::id), kOne);
  w.Doubles(res + "/x0", Column(r.tracers, &TracerResidence::x0), kMetre);
  w.Doubles(res + "/time", Column(r.tracers, &TracerResidence::time), kSecond);
  w.Attr(res + "/time", "missing", "NaN for a tracer that did not leave");
  w.Doubles(res + "/rt", Column(r.tracers, &TracerResidence::rt), kOne);

  const std::string prof = g + "/rt_profile";
  w.Strings(prof + "/label", Column(r.rt_profile, &RtBin::label), kText);
  w.Doubles(prof + "/x0", Column(r.rt_profile, &RtBin::x0), kMetre);
  w.Doubles(prof + "/x1", Column(r.rt_profile, &RtBin::x1), kMetre);
  w.Int64s(prof + "/count", Column(r.rt_profile, &RtBin::count), kOne);
  w.Doubles(prof + "/mean", Column(r.rt_profile, &RtBin::mean), kOne);
  w.Doubles(prof + "/min", Column(r.rt_profile, &RtBin::min), kOne);
  w.Doubles(prof + "/max", Column(r.rt_profile, &RtBin::max), kOne);
  w.Doubles(prof + "/ci95_low", Column(r.rt_profile, &RtBin::ci_lo), kOne);
  w.Doubles(prof + "/ci95_high", Column(r.rt_profile, &RtBin::ci_hi), kOne);
  w.Int64s(prof + "/censored", Column(r.rt_profile, &RtBin::censored), kOne);
  w.Doubles(prof + "/mean_censored_at_stop", Column(r.rt_profile, &RtBin::mean_censored_at_stop), kOne);

  // The time the field, region, voidage and mass-balance averages cover
  // (hxdem::AveragingWindow), and the bed surface it was cut by.
  const AveragingWindow& aw = r.window;
  const std::string win = g + "/averaging_window";
  w.Group(win);
  w.Attr(win, "units",
         "requested_start, requested_end, start, end, surface_below_at s (physical); inlet_z, margin, "
         "surface_at_end m; shortened 0/1; samples, error_batches count; correlation_time s (physical)");
  w.Attr(win, "requested_start", aw.requested_start);
  w.Attr(win, "requested_end", aw.requested_end);
  w.Attr(win, "start", aw.start);
  w.Attr(win, "end", aw.end);
  w.Attr(win, "shortened", static_cast<int64_t>(aw.shortened ? 1 : 0));
  w.Attr(win, "inlet_z", aw.inlet_z);
  w.Attr(win, "margin", aw.margin);
  w.Attr(win, "surface_below_at", aw.surface_below_at);
  w.Attr(win, "surface_at_end", aw.surface_at_end);
  w.Attr(win, "samples", aw.samples);
  w.Attr(win, "error_batches", static_cast<int64_t>(aw.error_batches));
  w.Attr(win, "correlation_time", aw.correlation_time);
  w.Attr(win, "note", aw.note);
  w.Doubles(win + "/surface_time", aw.surface_time, kSecond);
  w.Doubles(win + "/surface_z", aw.surface_z, kMetre);
  w.Attr(win + "/surface_z", "meaning",
         "bed surface at each field sample: per column of two largest diameters the highest particle top, "
         "the lowest column; -inf where a column held no particle");
}

void WriteFields(H5Writer& w, const StudyResult& r, const std::string& at = "") {
  const FieldGrid& g = r.field;
  const hsize_t nx = std::max(g.nx, 0), nz = std::max(g.nz, 0);
  const std::string f = at + "/fields";
  w.Group(f);
  w.Attr(f, "time_scale", r.stats.time_scale);
  w.Attr(f, "nx", static_cast<int64_t>(nx));
  w.Attr(f, "nz", static_cast<int64_t>(nz));
  w.Attr(f, "x0", g.x0);
  w.Attr(f, "z0", g.z0);
  w.Attr(f, "dx", g.dx);
  w.Attr(f, "dz", g.dz);
  w.Attr(f, "samples", g.samples);
  w.Attr(f, "layout", "[nz][nx], cell (i, k) at k * nx + i, z up");
  // An empty vector means the engine did not compute that field: write an
  // empty dataset so the path exists but no fake zeros do.
  auto grid = [&](size_t n) -> std::vector<hsize_t> {
    return n == 0 ? std::vector<hsize_t>{0, nx} : std::vector<hsize_t>{nz, nx};
  };
  w.Doubles(f + "/vx", grid(g.vx.size()), g.vx.data(), kSpeed);
  w.Doubles(f + "/vz", grid(g.vz.size()), g.vz.data(), kSpeed);
  w.Doubles(f + "/solid_fraction", grid(g.solid_fraction.size()), g.solid_fraction.data(), kOne);
  w.Int32s(f + "/slow_cell", grid(g.slow_cell.size()), g.slow_cell.data(), kOne);
  std::vector<double> x(nx), z(nz);
  for (hsize_t i = 0; i < nx; ++i) x[i] = g.x0 + (static_cast<double>(i) + 0.5) * g.dx;
  for (hsize_t k = 0; k < nz; ++k) z[k] = g.z0 + (static_cast<double>(k) + 0.5) * g.dz;
  w.Doubles(f + "/x", x, kMetre);
  w.Doubles(f + "/z", z, kMetre);
}

void WriteTrajectories(H5Writer& w, const StudyResult& r) {
  w.Group("/trajectories");
  w.Attr("/trajectories", "time_scale", r.stats.time_scale);
  for (const Trajectory& t : r.trajectories) {
    const std::string g = "/trajectories/" + std::to_string(t.id);
    w.Group(g);
    w.Attr(g, "id", t.id);
    w.Doubles(g + "/time", t.physical_time, kSecond);
    w.Doubles(g + "/position", {t.positions.size(), 3}, Flatten(t.positions).data(), kMetre);
  }
}

// `series`: the run whose flux series goes under mass_balance/series (the
// pooled tables have none of their own).
void WriteTables(H5Writer& w, const StudyResult& r, const StudyResult& series, const std::string& at = "") {
  const std::string reg = at + "/regions", vo = at + "/voidage", mb = at + "/mass_balance";
  w.Group(reg);
  w.Attr(reg, "time_scale", r.stats.time_scale);
  w.Strings(reg + "/name", Column(r.regions, &RegionVelocity::name), kText);
  w.Doubles(reg + "/vx", Column(r.regions, &RegionVelocity::vx), kSpeed);
  w.Doubles(reg + "/vz", Column(r.regions, &RegionVelocity::vz), kSpeed);
  w.Doubles(reg + "/area", Column(r.regions, &RegionVelocity::area), "m^2");
  w.Doubles(reg + "/solid_fraction", Column(r.regions, &RegionVelocity::solid_fraction), kOne);
  w.Doubles(reg + "/vx_std_error", Column(r.regions, &RegionVelocity::vx_std_error), kSpeed);
  w.Doubles(reg + "/vz_std_error", Column(r.regions, &RegionVelocity::vz_std_error), kSpeed);
  w.Doubles(reg + "/solid_fraction_std_error", Column(r.regions, &RegionVelocity::solid_fraction_std_error),
            kOne);
  w.Int64s(reg + "/samples", Column(r.regions, &RegionVelocity::samples), kOne);

  w.Group(vo);
  w.Strings(vo + "/name", Column(r.voidages, &VoidageResult::name), kText);
  w.Doubles(vo + "/voidage", Column(r.voidages, &VoidageResult::voidage), kOne);
  w.Doubles(vo + "/std_error", Column(r.voidages, &VoidageResult::std_error), kOne);
  w.Int64s(vo + "/samples", Column(r.voidages, &VoidageResult::samples), kOne);

  w.Group(mb);
  w.Attr(mb, "time_scale", r.stats.time_scale);
  w.Doubles(mb + "/z", Column(r.flux, &FluxCheck::z), kMetre);
  w.Doubles(mb + "/measured", Column(r.flux, &FluxCheck::measured), "m^3/s");
  w.Doubles(mb + "/expected", Column(r.flux, &FluxCheck::expected), "m^3/s");
  w.Doubles(mb + "/relative_error", Column(r.flux, &FluxCheck::relative_error), kOne);
  const FluxSeries& fs = series.flux_series;
  w.Doubles(mb + "/series/time", fs.time, kSecond);
  w.Doubles(mb + "/series/measured", {fs.time.size(), series.flux.size()}, fs.measured.data(), "m^3/s");
  w.Doubles(mb + "/series/expected", fs.expected, "m^3/s");
}

void WriteRun(H5Writer& w, const StudyResult& r, const StudyConfig& c, const std::string& at = "") {
  const RunStatistics& s = r.stats;
  const std::string g = at + "/run";
  w.Group(g);
  // Attributes cannot carry a "unit" attribute themselves; this one lists them.
  w.Attr(g, "units",
         "dt s; rayleigh_time s; settle_time s (simulated); discharge_physical_time s "
         "(physical); wall_seconds s; particle_steps_per_second 1/s; baffle_speed m/s "
         "(physical); width, height, depth m; others dimensionless");
  w.Attr(g, "particles", s.particles);
  w.Attr(g, "steps", s.steps);
  w.Attr(g, "settle_steps", s.settle_steps);
  w.Attr(g, "discharge_steps", s.discharge_steps);
  w.Attr(g, "dt", s.dt);
  w.Attr(g, "rayleigh_time", s.rayleigh_time);
  w.Attr(g, "time_scale", s.time_scale);
  w.Attr(g, "settle_time", s.settle_time);
  w.Attr(g, "discharge_physical_time", s.discharge_physical_time);
  w.Attr(g, "wall_seconds", s.wall_seconds);
  w.Attr(g, "particle_steps_per_second", s.particle_steps_per_second);
  w.Attr(g, "threads", static_cast<int64_t>(s.threads));
  w.Attr(g, "engine_version", s.engine_version);
  w.Attr(g, "baffle_speed", c.baffle_speed);
  w.Attr(g, "width", c.width);
  w.Attr(g, "height", c.height);
  w.Attr(g, "depth", c.depth);
  w.Attr(g, "tubes", static_cast<int64_t>(c.tubes.size()));
  w.Attr(g, "seed", static_cast<int64_t>(c.seed));
}

// The pooled layout's additions at the root: the replica count, which
// replica the particle data and fields are of, how the root's tables pool
// (their *_std_error are the between-replica errors) and each tracer's replica.
void WritePooled(H5Writer& w, const PooledResults& pooled) {
  w.Attr("/", "replicas", static_cast<int64_t>(pooled.replicas));
  for (const char* g : {"/particles/tracers", "/particles/bed", "/particles/final", "/fields", "/trajectories"}) {
    w.Attr(g, "replica", static_cast<int64_t>(0));
  }
  w.Attr("/mass_balance/series", "replica", static_cast<int64_t>(0));
  w.Attr("/regions", "pooled",
         "mean over the replicas; *_std_error the between-replica standard error s / sqrt(N); samples summed");
  w.Attr("/voidage", "pooled", "mean over the replicas; std_error the between-replica standard error s / sqrt(N)");
  w.Attr("/mass_balance", "pooled", "mean over the replicas");
  w.Attr("/observables/averaging_window", "replica", static_cast<int64_t>(0));
  w.Int32s("/observables/residence/replica", {pooled.tracer_replica.size()}, pooled.tracer_replica.data(), kOne);
  w.Attr("/observables/residence/replica", "meaning", "the replica (0-based, seed = run/seed + replica) of each tracer");
}

// Writes the whole file: `tables` at the root and, with `replicas`, each of
// them under /replicas/<i>; particle data and the grid are `heavy`'s.
Status WriteFile(const StudyResult& tables, const StudyResult& heavy, const PooledResults* pooled,
                 const std::vector<StudyResult>* replicas, const StudyConfig& c, const std::string& case_json,
                 const std::string& case_hash, const std::string& path,
                 const std::vector<std::string>& area_notes) {
  Status shapes = CheckShapes(heavy);
  if (!shapes.ok()) return shapes;
  if (replicas != nullptr) {
    for (const StudyResult& r : *replicas) {
      if (Status s = CheckShapes(r); !s.ok()) return s;
    }
  }
  const std::string tmp = TempPathFor(path);
  Status written;
  {
    Result<std::unique_ptr<H5Writer>> created = H5Writer::Create(tmp);
    if (!created.ok()) return created.status();
    H5Writer& w = *created.value();
    WriteRoot(w, tables, case_json, case_hash);
    WriteH5md(w, heavy);
    WriteTracers(w, heavy, c);
    WriteBed(w, heavy, c);
    WriteFinal(w, heavy, c);
    WriteObservables(w, tables);
    WriteFields(w, heavy);
    WriteTrajectories(w, heavy);
    WriteTables(w, tables, heavy);
    WriteRun(w, tables, c);
    WriteGeometry(w, c, area_notes);
    if (pooled != nullptr && replicas != nullptr) {
      WritePooled(w, *pooled);
      w.Group("/replicas");
      w.Attr("/replicas", "contents",
             "each replica's own tables, fields and run statistics; particle data only at the root (replica 0)");
      StudyConfig replica_config = c;
      for (size_t i = 0; i < replicas->size(); ++i) {
        const StudyResult& r = (*replicas)[i];
        const std::string at = "/replicas/" + std::to_string(i);
        w.Group(at);
        replica_config.seed = c.seed + i;
        WriteObservables(w, r, at);
        WriteFields(w, r, at);
        WriteTables(w, r, r, at);
        WriteRun(w, r, replica_config, at);
      }
    }
    written = w.Close();
  }
  if (!written.ok()) {
    std::remove(tmp.c_str());
    return written;
  }
  return CommitTempFile(tmp, path);
}

}  // namespace

Status WriteReplicaResultsH5(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                             const StudyConfig& c, const std::string& case_json, const std::string& case_hash,
                             const std::string& path, const std::vector<std::string>& area_notes) {
  if (replicas.empty()) return Status::InvalidArgument("no replica results to write (runner bug: report it)");
  return WriteFile(pooled.tables, replicas.front(), &pooled, &replicas, c, case_json, case_hash, path, area_notes);
}

Status WriteResultsH5(const StudyResult& r, const StudyConfig& c, const std::string& case_json,
                      const std::string& case_hash, const std::string& path,
                      const std::vector<std::string>& area_notes) {
  return WriteFile(r, r, nullptr, nullptr, c, case_json, case_hash, path, area_notes);
}

}  // namespace hxdem::server
