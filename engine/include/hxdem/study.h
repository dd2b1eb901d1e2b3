// The heat-exchanger study: fill, settle, tag the tracer layer, discharge, and
// the analyses computed while the run proceeds.
//
// Coordinates: x across the width (0..width), y along the tubes (depth,
// periodic by default), z up; the outlet is z = 0 and the inlet z = height.
// Time scaling: the baffle moves K times faster than the physical speed; every
// reported time is simulated time x K and every velocity simulated velocity / K.
//
// This header is the contract between the engine and its users (local runner,
// server): plain data in, plain data out, no I/O.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hxdem/common/bed_formulas.h"
#include "hxdem/common/status.h"
#include "hxdem/contact_options.h"
#include "hxdem/material.h"
#include "hxdem/vec.h"

namespace hxdem {

struct Rect {  // an axis-aligned rectangle in the x-z plane [m]
  double x0 = 0, x1 = 0, z0 = 0, z1 = 0;
  bool operator==(const Rect&) const = default;
};

// A named set of rectangles (a flow region or a voidage area).
struct NamedArea {
  std::string name;
  std::vector<Rect> rects;
  bool operator==(const NamedArea&) const = default;
};

struct TubeSpec {
  double x = 0, z = 0;  // centre [m]
  double radius = 0;    // [m]
  bool operator==(const TubeSpec&) const = default;
};

// A size class of a polydisperse mixture: diameter [m] and number fraction.
struct SizeClass {
  double diameter = 0.04;
  double number_fraction = 1.0;
  bool operator==(const SizeClass&) const = default;
};

// How the bed is made before it settles (cases/README.md "Fill").
enum class FillMode {
  // A jittered lattice over the whole storage area at once (1.05 d spacing,
  // +-0.02 d jitter), which then settles.
  kLattice,
  // Poured from above in batches (bed::kPourLayerDiameters and the other
  // kPour constants of hxdem/common/bed_formulas.h): random non-overlapping
  // positions in a layer just above the highest particle, a downward
  // insertion speed, one batch every bed::PourBatchPeriod until FillCount
  // particles are in; then the settle phase.
  kPoured,
};

// Defaults: the paper's reference case, the same as the case library's
// (proto/case/case_defaults.cc); study_from_case_test checks that
// StudyConfigFromCase(Case{}) equals StudyConfig{}.
struct StudyConfig {
  bool operator==(const StudyConfig&) const = default;

  // Materials: index 0 particles, index 1 walls (paper Table 1 by default).
  MaterialTable materials = MaterialTable::PaperDefaults();
  int particle_material = 0;
  int wall_material = 1;
  std::vector<SizeClass> sizes = {SizeClass{}};  // monodisperse 40 mm default

  // Exchanger geometry [m].
  double width = 3.0;
  double height = 0.81;        // outlet z = 0 to inlet z = height
  double depth = 0.20;
  bool periodic_depth = true;  // if false, flat walls at y = 0 and y = depth
  double fill_height = 1.81;   // bed filled up to this z (storage above the inlet)
  // Side walls and lid reach at least this z, and 2 d above the fill lattice.
  // A poured fill: this z (0: bed::PourWallTop), and its insertion layer
  // must stay below it.
  double wall_top = 0.0;
  double outlet_extension = 0.0;  // side walls continue this far below z = 0; 0: without end
  std::vector<TubeSpec> tubes;

  // Baffle: a plane across the width, moving down during discharge.
  double baffle_z0 = 0.0;       // initial position [m]
  double baffle_speed = 6e-4;   // physical speed, downward [m/s]
  double time_scale = 1.0;      // K >= 1

  // Tracer layer: particles whose centres lie in [tracer_z0, tracer_z1] at the
  // start of discharge.
  double tracer_z0 = 0.77;
  double tracer_z1 = 0.81;
  int tracked_particles = 8;  // trajectories recorded for this many tracers

  // The fill: FillCount particles either way.
  FillMode fill_mode = FillMode::kLattice;
  double pour_speed = 0.5;  // poured: downward speed of a created sphere [m/s], >= 0

  // Numerics.
  double dt = 0.0;            // [s]; 0: dt_fraction x Rayleigh time
  double dt_fraction = 0.2;
  bool force_dt = false;
  // The case library's default rolling model is cdt (the pair's relative
  // spin; docs/validation.md section 3), not ContactOptions' own default.
  ContactOptions contact{.rolling_model = RollingModel::kCdt};
  uint64_t seed = 1;
  int threads = 0;            // 0: all cores

  // Settling: the bed is at rest when the kinetic energy per particle is below
  // settle_ke_per_particle [J] and the largest speed below
  // settle_speed_fraction x (baffle_speed x K). Fails after settle_max_time.
  double settle_ke_per_particle = 1e-7;
  double settle_speed_fraction = 0.5;
  // > 0: the speed limit is this [m/s] instead, independent of K (one
  // settled bed for every K of a case). 0: the fraction rule.
  double settle_max_speed = 0.0;
  double settle_max_time = 10.0;  // simulated seconds of settling (after a pour's last batch)
  double settle_check_interval = 0.02;  // simulated seconds between checks

  // Discharge ends when every tracer has crossed z = 0, or after this physical
  // time [s] (then the result counts the tracers that did not leave).
  double max_physical_time = 4000.0;

  // Analyses.
  std::vector<double> rt_bin_edges;  // x edges of the RT profile bins [m]; empty: automatic
  std::vector<std::string> rt_bin_labels;  // one per bin (optional)
  double field_dx = 0.04, field_dz = 0.04;  // velocity / solid-fraction grid [m]
  double field_z0 = 0.0, field_z1 = 0.0;    // grid extent in z; z1 0: height
  // The steady part of discharge for time averages, as fractions of the
  // discharge duration (by baffle travel): averages over [start, end].
  double average_start_fraction = 0.1;
  double average_end_fraction = 0.9;
  // ...and only while the exchanger is full: the window ends at the first
  // sample at which the bed surface (BedSurfaceHeight, hxdem/analysis.h) lies
  // below the inlet (z = height) + surface_margin [m] (AveragingWindow).
  // 0.08: 2 diameters of the default 40 mm sphere (the case library's
  // default is 2 mean diameters).
  double surface_margin = 0.08;
  double sample_interval_physical = 2.0;  // [s] between field / flux samples
  std::vector<NamedArea> regions;  // flow regions (BL, FAR, MFRC, ...); empty: none
  std::vector<NamedArea> voidage_areas;
  double slow_cell_threshold = 0.1;  // data-driven regions: |vz| < (1 - t) x bulk
  std::vector<double> pattern_times_physical;  // tracer-layer snapshots at these times [s]
  std::vector<double> flux_planes_z;           // mass-balance planes; empty: automatic
  int64_t max_particles = bed::kDefaultMaxParticles;  // refuse fills above this
};

// The names users read are the client's (hxdem::cli::PhaseName of the proto
// phase, server/runner/results_proto.h translates).
enum class Phase { kQueued, kFilling, kSettling, kDischarging, kAnalysing, kWriting, kDone };

struct Progress {
  Phase phase = Phase::kQueued;
  double sim_time = 0.0;       // simulated time since the phase began [s]
  double physical_time = 0.0;  // discharge time x K [s]
  int64_t step = 0;            // total steps so far
  double fraction = 0.0;       // of the whole study, 0..1
  double eta_seconds = -1.0;   // wall time left, <0 unknown
  double particle_steps_per_second = 0.0;
  int64_t particles = 0;
  int64_t tracers_out = 0;
  int64_t tracers_total = 0;
  double time_scale = 1.0;      // K of the study: physical_time = sim_time x K in discharge
};

// Called from the simulation thread at most every ~0.2 s of wall time.
using ProgressObserver = std::function<void(const Progress&)>;

struct TracerResidence {
  int64_t id = 0;
  double x0 = 0.0;       // x at the start of discharge [m]
  double time = 0.0;     // physical residence time [s] (NaN if it did not leave)
  double rt = 0.0;       // time / mean time
};

struct RtBin {
  std::string label;
  double x0 = 0, x1 = 0;
  int64_t count = 0;                  // tracers of the bin that left
  double mean = 0, min = 0, max = 0;  // RT statistics of the tracers starting in the bin that left
  // 95 % bootstrap interval of `mean` (NaN below 2 tracers).
  double ci_lo = 0, ci_hi = 0;
  // Tracers of the bin still inside at the stop, and the bin's mean RT with
  // each of them counted at the stop time: a lower bound of the true mean
  // (equal to `mean` when none is censored; NaN if the stop time is unknown).
  int64_t censored = 0;
  double mean_censored_at_stop = 0;
};

// Coarse-grained fields on a regular x-z grid, averaged over depth and over
// the steady part of the discharge. Cell (i, k) is at index k * nx + i.
struct FieldGrid {
  int nx = 0, nz = 0;
  double x0 = 0, z0 = 0, dx = 0, dz = 0;
  std::vector<double> vx, vz;            // mass-weighted mean velocity, physical [m/s]
  std::vector<double> solid_fraction;    // time-averaged [-]
  std::vector<int32_t> slow_cell;        // 1 where |vz| < (1 - threshold) x bulk
  int64_t samples = 0;
};

// Each mean with its batch-means standard error (AveragingWindow's
// error_batches consecutive batches of the window's samples; NaN when fewer
// than 2 fit, see ErrorBatches in hxdem/analysis.h).
struct RegionVelocity {
  std::string name;
  double vx = 0, vz = 0;        // mass-weighted mean, physical [m/s]
  double area = 0;              // x-z area inside the walls less the tubes' cross-sections [m^2]
  double solid_fraction = 0;
  double vx_std_error = 0, vz_std_error = 0;  // physical [m/s]
  double solid_fraction_std_error = 0;        // [-]
  int64_t samples = 0;
};

struct VoidageResult {
  std::string name;
  double voidage = 0;     // 1 - solid fraction, time-averaged [-]
  double std_error = 0;   // standard error of the time average [-]
  int64_t samples = 0;
};

// The averaging window the field, region, voidage and flux averages used.
// Requested: [average_start_fraction, average_end_fraction] x H / v_b. Used:
// it ends at the first, in time, of the requested end, the end of the
// discharge, and the first field sample at which the bed surface
// (BedSurfaceHeight, hxdem/analysis.h) lay below the inlet + surface_margin;
// start = min(requested start, end). start == end: no sample was averaged.
struct AveragingWindow {
  double requested_start = 0, requested_end = 0;  // physical [s]
  double start = 0, end = 0;                      // used, physical [s]
  bool shortened = false;  // end < requested_end (`note` says why)
  double inlet_z = 0;      // the exchanger's inlet, z = height [m]
  double margin = 0;       // surface_margin [m]
  // Physical time [s] of the first sample with the bed surface below
  // inlet + margin, and the surface there [m]; NaN if it never was.
  double surface_below_at = 0, surface_at_end = 0;
  int64_t samples = 0;  // field / area samples inside the window
  // The standard errors of the region and voidage means: batch means over
  // this many consecutive batches of the samples (0: too few samples for 2
  // batches, errors NaN), each at least `correlation_time` long: d / v_b,
  // the time the bed takes to move one largest diameter [s physical].
  int error_batches = 0;
  double correlation_time = 0;
  std::string note;     // one sentence for a reader: the window used and, if shortened, why
  // The bed surface at every field sample of the discharge (inside the
  // window or not): physical time [s] and height [m].
  std::vector<double> surface_time, surface_z;
};

struct FluxCheck {
  double z = 0;                // plane height [m]
  double measured = 0;         // solids volume flux through the plane, physical [m^3/s]
  double expected = 0;         // baffle flux v_b W D x solid fraction of the window's discharged solids
  double relative_error = 0;
};

struct PatternSnapshot {
  double physical_time = 0;
  std::vector<int64_t> ids;         // the tracers
  std::vector<Vec3> positions;      // of the tracers, parallel to ids
  std::vector<Vec3> bed_positions;  // every particle (bulk and tracers), indexed by id
  std::vector<Vec3> bed_velocities; // every particle, indexed by id, physical [m/s]
};

// The mass balance over time: the solids flux through each plane in every
// sample window of the discharge (sample_interval_physical), beside the baffle
// flux of the same window. FluxCheck is its average over the steady part.
struct FluxSeries {
  std::vector<double> time;      // end of each window, physical [s]
  std::vector<double> measured;  // [windows][planes] row-major, physical [m^3/s]
  std::vector<double> expected;  // baffle flux in each window (its slab below the outlet), physical [m^3/s]
};

struct Trajectory {
  int64_t id = 0;
  std::vector<double> physical_time;
  std::vector<Vec3> positions;
};

struct RunStatistics {
  int64_t particles = 0;
  int64_t steps = 0;
  int64_t settle_steps = 0;     // steps from the start until the bed was at rest (a pour included)
  int64_t discharge_steps = 0;
  double dt = 0;
  double rayleigh_time = 0;
  double time_scale = 1;
  double settle_time = 0;             // simulated, from the start until at rest (a pour included) [s]
  double discharge_physical_time = 0; // [s]
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  int threads = 1;
  std::string engine_version;
};

struct FinalParticles {  // state at the end of the run
  std::vector<int64_t> id;
  std::vector<Vec3> position, velocity;
  std::vector<double> radius;
  std::vector<uint32_t> tags;
};

struct StudyResult {
  RunStatistics stats;
  int64_t tracers_total = 0;
  int64_t tracers_out = 0;
  double mean_residence_time = 0;  // physical [s]
  std::vector<TracerResidence> tracers;
  std::vector<RtBin> rt_profile;
  FieldGrid field;
  std::vector<RegionVelocity> regions;
  std::vector<VoidageResult> voidages;
  AveragingWindow window;  // the window of field, regions, voidages and flux
  std::vector<FluxCheck> flux;
  FluxSeries flux_series;
  std::vector<PatternSnapshot> patterns;
  std::vector<Trajectory> trajectories;
  FinalParticles final_state;
};

// The REQUIRES guard of RunStudy (which calls it, once): the preconditions
// the engine relies on (materials and their indices, positive sizes, a bed
// wider and deeper than a particle, positive height, speed, K and grid
// steps, tubes with a radius). Not a validator: whether a case makes sense
// (K >= 1, fractions summing to 1, tubes inside the walls, the periodic
// depth, dt against the Rayleigh time, limits) is the case library's to tell
// the user, with field paths (casefile::ValidateCase). A failure here is a
// caller's bug; kInvalidArgument lists every broken precondition.
Status CheckStudyConfig(const StudyConfig& c);

// Particles the fill makes (exactly: either fill places this many):
// bed::FillCount of the bed from the baffle to fill_height, less the tubes
// below the fill height, at bed::kFillPacking. The case library's
// EstimateParticleCount gives the same number for the same case.
int64_t FillCount(const StudyConfig& c);

// Runs the whole study on this thread. `stop` (may be null) is polled at least
// every ~0.2 s of wall time; when it becomes true the study returns
// Status::Cancelled. `observer` (may be empty) receives progress.
Result<StudyResult> RunStudy(const StudyConfig& config, const ProgressObserver& observer,
                             const std::atomic<bool>* stop);

// Default region and voidage-area definitions of REPRODUCTION.md, derived from
// the geometry (tube columns found from the tubes' x positions). Every
// rectangle is cut at the side walls (0 <= x <= width), a voidage rectangle
// also at the bed's bottom (z >= baffle_z0) and, beside two lower tubes
// closer than 4 d, at the midpoint between them; one left with no room is
// dropped, and an area left with no rectangle is not made. `notes` (may be
// null) gets one sentence for each area not made and each rectangle cut or
// dropped, saying why (e.g. "region MFRL not made: no room between the left
// BL (to x = 0.08 m) and the FAR about the tube column at x = 0.15 m (from
// x = 0.08 m)"), and one for each rectangle holding part of a tube (left
// out of the area measured), so that a run can say what its results leave
// out.
std::vector<NamedArea> DefaultRegions(const StudyConfig& c, double boundary_layer_width,
                                      double far_half_width, std::vector<std::string>* notes = nullptr);
std::vector<NamedArea> DefaultVoidageAreas(const StudyConfig& c, std::vector<std::string>* notes = nullptr);

const char* EngineVersion();

// The settling test's largest-speed limit [m/s]: settle_max_speed if set,
// else settle_speed_fraction x baffle_speed x K.
double SettleSpeedLimit(const StudyConfig& c);

}  // namespace hxdem
