// hxdem-bench: throughput of the DEM engine on a settled paper-case bed.
//
// 1. Settle a 12,000-sphere slab (3.0 m x 0.2 m, periodic depth) until it is
//    at rest (every sphere slower than --rest-speed, kinetic energy below
//    --rest-ke per sphere), at a larger time step (0.2 Rayleigh time) than the
//    timed runs.
// 2. Time `steps` steps at dt = 2e-5 s on one thread and on all threads,
//    restoring the settled state before each of `repeats` repetitions; quote
//    the median.
// 3. Scaling: settle one tile bed (--tile spheres, same height), make each
//    sweep size from copies of it along the periodic depth (exactly at rest,
//    histories carried), time it on all threads and report its cost per
//    particle-step as a ratio to the base bed's: a linear-cost engine stays
//    within +-30%.
// With --bed FILE it instead times a bed read from a file (the LIGGGHTS-settled
// bed of bench/vs_liggghts.sh, which compares the two codes side by side).
// Prints figures only (no reference figures from elsewhere: ratios against
// another code are measured by vs_liggghts.sh); exit status 0 unless a setup
// step fails (2 for bad flags).
#include <omp.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/bed_file.h"
#include "bench/bench_flags.h"
#include "bench/slab_bed.h"

namespace hxdem::bench {
namespace {

constexpr double kLinearTolerance = 0.30;

struct Timing {
  int64_t particles = 0;
  int threads = 0;
  double median_s = 0;               // wall time of `steps` steps [s]
  double particle_steps_per_s = 0;
  double ns_per_particle_step = 0;
  int64_t builds = 0;                // neighbour-list builds in one repetition
  double coordination = 0;           // mean contacts per particle: 2 x pair contacts / N (walls excluded)
  double bytes_per_particle = 0;
  double list_entries = 0;           // Verlet-list pairs per particle (within cutoff + skin)
  const char* path = "";             // the step at the last build (StepPathName)
  int64_t deferred = 0;              // the particles the sweep defers on these threads
};

// SimulationStats::step_path as printed.
const char* StepPathName(ThreadedStep p) { return p == ThreadedStep::kTwoPhase ? "two-phase" : "sweep"; }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the process, all threads [s]. On a shared machine a run's wall
// time includes the time its threads waited for a core; its CPU time does
// not (it still includes what other programs' cache and memory use costs).
double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Result<Timing> TimeBed(const SlabSpec& spec, const SimulationState& settled, const BenchFlags& flags,
                       int threads) {
  Result<std::unique_ptr<Simulation>> made =
      RestoredSlab(spec, settled, flags.dt, threads, TimedRollingModel(flags));
  if (!made.ok()) return made.status();
  Simulation& sim = *made.value();
  std::vector<double> runs;
  Timing t;
  t.particles = spec.particles;
  t.threads = sim.threads();  // the engine uses fewer on small beds
  for (int r = 0; r < flags.repeats; ++r) {
    if (Status s = sim.RestoreState(settled); !s.ok()) return s;
    const int64_t builds0 = sim.stats().neighbour_builds;
    const auto t0 = std::chrono::steady_clock::now();
    sim.Step(flags.steps);
    runs.push_back(Seconds(t0));
    t.builds = sim.stats().neighbour_builds - builds0;
  }
  t.median_s = Median(runs);
  const double ps = static_cast<double>(spec.particles) * static_cast<double>(flags.steps);
  t.particle_steps_per_s = ps / t.median_s;
  t.ns_per_particle_step = 1e9 * t.median_s / ps;
  const SimulationStats st = sim.stats();
  t.coordination = 2.0 * static_cast<double>(st.active_contacts) / static_cast<double>(spec.particles);
  t.bytes_per_particle = static_cast<double>(st.bytes) / static_cast<double>(spec.particles);
  t.list_entries = static_cast<double>(st.pair_entries) / static_cast<double>(spec.particles);
  t.path = StepPathName(st.step_path);
  t.deferred = st.deferred;
  return t;
}

RestCriterion Rest(const BenchFlags& flags) {
  RestCriterion rest;
  rest.max_speed = flags.rest_speed;
  rest.kinetic_energy_per_particle = flags.rest_ke;
  rest.max_simulated_s = flags.settle_max_s;
  return rest;
}

void PrintSettled(const SlabSpec& spec, const SettledBed& bed) {
  std::printf("settled %7lld particles (%.2f m x %.2f m slab) to rest: %lld steps of %.3g s = %.3f s simulated "
              "in %.1f s wall; KE %.3g J (%.2g J/particle), max speed %.3g m/s\n",
              static_cast<long long>(spec.particles), spec.width(), spec.depth, static_cast<long long>(bed.steps),
              bed.dt, bed.simulated_s, bed.wall_s, bed.kinetic_energy,
              bed.kinetic_energy / static_cast<double>(spec.particles), bed.max_speed);
  std::fflush(stdout);
}

Result<SettledBed> Settle(const SlabSpec& spec, const BenchFlags& flags, int threads) {
  Result<SettledBed> bed = SettleSlab(spec, Rest(flags), flags.settle_dt_fraction, threads);
  if (bed.ok()) PrintSettled(spec, bed.value());
  return bed;
}

// `copies` copies of `state` along the depth (TileAlongDepth), re-sorted
// into the engine's cell order with --resort.
Result<SimulationState> Tiled(const SlabSpec& tile, const SimulationState& state, int copies, const BenchFlags& flags,
                              int threads, SlabSpec* out) {
  Result<SimulationState> big = TileAlongDepth(tile, state, copies, out);
  if (!big.ok() || !flags.resort) return big;
  return ResortedLikeARun(*out, big.value(), flags.dt, threads, TimedRollingModel(flags));
}

// --bed FILE: the bed as read (at rest, no history), timed `repeats` times.
int RunBed(const BenchFlags& flags) {
  Result<std::vector<Sphere>> spheres = ReadBedFile(flags.bed);
  if (!spheres.ok()) {
    std::fprintf(stderr, "hxdem-bench: %s\n", spheres.status().message().c_str());
    return 1;
  }
  SlabSpec spec;
  spec.particles = static_cast<int64_t>(spheres->size());
  const int threads = flags.threads > 0 ? flags.threads : omp_get_num_procs();
  const RollingModel rolling = TimedRollingModel(flags);
  Result<SimulationState> state = StateFromSpheres(spec, spheres.value());
  if (state.ok() && flags.resort) state = ResortedLikeARun(spec, state.value(), flags.dt, threads, rolling);
  if (!state.ok()) {
    std::fprintf(stderr, "hxdem-bench: %s: %s\n", flags.bed.c_str(), state.status().message().c_str());
    return 1;
  }
  Result<std::unique_ptr<Simulation>> made = RestoredSlab(spec, state.value(), flags.dt, threads, rolling);
  if (!made.ok()) {
    std::fprintf(stderr, "hxdem-bench: %s: %s\n", flags.bed.c_str(), made.status().message().c_str());
    return 1;
  }
  Simulation& sim = *made.value();
  std::vector<double> runs, cpu_runs;
  int64_t builds = 0;
  for (int r = 0; r < flags.repeats; ++r) {
    if (Status s = sim.RestoreState(state.value()); !s.ok()) {
      std::fprintf(stderr, "hxdem-bench: %s\n", s.message().c_str());
      return 1;
    }
    const int64_t builds0 = sim.stats().neighbour_builds;  // the state's count (1 after a re-sort)
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = CpuSeconds();
    sim.Step(flags.steps);
    cpu_runs.push_back(CpuSeconds() - c0);
    runs.push_back(Seconds(t0));
    builds = sim.stats().neighbour_builds - builds0;
  }
  const double ps = static_cast<double>(spec.particles) * static_cast<double>(flags.steps);
  const double median = Median(runs);
  const SimulationStats st = sim.stats();
  const double base_ns = 1e9 * median / ps;
  const double base_cpu_ns = 1e9 * Median(cpu_runs) / ps;
  std::printf("bed: file=%s particles=%lld threads=%d rolling=%s pair_kernel_lanes=%d steps=%lld dt=%.3g "
              "repeats=%d seconds=%.4f particle_steps_per_s=%.6g cpu_ns_per_particle_step=%.2f builds=%lld "
              "contacts_per_particle=%.3f max_speed=%.3g resorted=%d path=%s deferred=%lld\n",
              flags.bed.c_str(), static_cast<long long>(spec.particles), sim.threads(), RollingName(rolling),
              st.pair_kernel_lanes,
              static_cast<long long>(flags.steps), sim.dt(), flags.repeats, median, ps / median, base_cpu_ns,
              static_cast<long long>(builds),
              2.0 * static_cast<double>(st.active_contacts) / static_cast<double>(spec.particles), sim.MaxSpeed(),
              flags.resort ? 1 : 0, StepPathName(st.step_path), static_cast<long long>(st.deferred));
  std::fflush(stdout);
  // Scaling: copies of the bed along the periodic depth (same contacts per
  // sphere), each timed like the bed.
  for (int64_t copies : flags.bed_copies) {
    SlabSpec tiled;
    Result<SimulationState> big = Tiled(spec, state.value(), static_cast<int>(copies), flags, threads, &tiled);
    if (!big.ok()) {
      std::fprintf(stderr, "hxdem-bench: tiling: %s\n", big.status().message().c_str());
      return 1;
    }
    Result<std::unique_ptr<Simulation>> tsim = RestoredSlab(tiled, big.value(), flags.dt, threads, rolling);
    if (!tsim.ok()) {
      std::fprintf(stderr, "hxdem-bench: %s\n", tsim.status().message().c_str());
      return 1;
    }
    std::vector<double> truns, cpu_truns;
    for (int r = 0; r < flags.repeats; ++r) {
      if (Status s = tsim.value()->RestoreState(big.value()); !s.ok()) return 1;
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = CpuSeconds();
      tsim.value()->Step(flags.steps);
      cpu_truns.push_back(CpuSeconds() - c0);
      truns.push_back(Seconds(t0));
    }
    const double tps = static_cast<double>(tiled.particles) * static_cast<double>(flags.steps);
    const double ns = 1e9 * Median(truns) / tps;
    const double cpu_ns = 1e9 * Median(cpu_truns) / tps;
    std::printf("bed-scaling: copies=%lld particles=%lld threads=%d ns_per_particle_step=%.2f ratio=%.3f "
                "cpu_ns_per_particle_step=%.2f cpu_ratio=%.3f bytes_per_particle=%.0f ring_slots=%lld "
                "far_slots=%lld resorted=%d path=%s deferred=%lld\n",
                static_cast<long long>(copies), static_cast<long long>(tiled.particles), tsim.value()->threads(),
                ns, ns / base_ns, cpu_ns, cpu_ns / base_cpu_ns,
                static_cast<double>(tsim.value()->stats().bytes) / static_cast<double>(tiled.particles),
                static_cast<long long>(tsim.value()->stats().ring_slots),
                static_cast<long long>(tsim.value()->stats().far_slots), flags.resort ? 1 : 0,
                StepPathName(tsim.value()->stats().step_path), static_cast<long long>(tsim.value()->stats().deferred));
    std::fflush(stdout);
  }
  return 0;
}

void PrintTiming(const Timing& t, const BenchFlags& flags) {
  std::printf("  %7lld particles, %2d thread(s): %.3g particle-steps/s, %.1f ns/particle-step "
              "(median of %d x %lld steps: %.2f s), %lld neighbour builds, %.2f contacts/particle, "
              "%.2f list pairs/particle, %.0f bytes/particle, %s step (%lld deferred)\n",
              static_cast<long long>(t.particles), t.threads, t.particle_steps_per_s, t.ns_per_particle_step,
              flags.repeats, static_cast<long long>(flags.steps), t.median_s, static_cast<long long>(t.builds),
              t.coordination, t.list_entries, t.bytes_per_particle, t.path, static_cast<long long>(t.deferred));
  std::fflush(stdout);
}

int Run(const BenchFlags& flags) {
  UseScalarPairKernel(flags.scalar_kernel);
  UseThreadedStep(flags.step);
  if (!flags.bed.empty()) return RunBed(flags);
  const auto start = std::chrono::steady_clock::now();
  const int all = flags.threads > 0 ? flags.threads : omp_get_num_procs();
  std::printf("hxdem-bench%s: paper-case bed, d = 40 mm, periodic depth 0.2 m, dt = %.3g s, "
              "Hertz-Mindlin + history, rolling %s (settled with constant); %d core(s), all = %d thread(s)\n",
              flags.quick ? " (quick)" : "", flags.dt, RollingName(TimedRollingModel(flags)), omp_get_num_procs(),
              all);

  SlabSpec base;
  base.particles = flags.base_particles;
  Result<SettledBed> bed = Settle(base, flags, all);
  if (!bed.ok()) {
    std::fprintf(stderr, "settling failed: %s\n", bed.status().message().c_str());
    return 1;
  }
  if (flags.resort) {
    Result<SimulationState> sorted = ResortedLikeARun(base, bed->state, flags.dt, all, TimedRollingModel(flags));
    if (!sorted.ok()) {
      std::fprintf(stderr, "re-sorting the bed failed: %s\n", sorted.status().message().c_str());
      return 1;
    }
    bed->state = std::move(sorted.value());
  }
  std::vector<Timing> base_timings;
  for (int threads : {1, all}) {
    if (threads == all && all == 1 && !base_timings.empty()) break;
    Result<Timing> t = TimeBed(base, bed->state, flags, threads);
    if (!t.ok()) {
      std::fprintf(stderr, "timing failed: %s\n", t.status().message().c_str());
      return 1;
    }
    PrintTiming(t.value(), flags);
    base_timings.push_back(t.value());
  }
  const Timing& one = base_timings.front();
  const Timing& both = base_timings.back();
  std::printf("  memory: %.0f bytes/particle (engine particles + lists)\n", both.bytes_per_particle);
  std::printf("hxdem: %.3g particle-steps/s on 1 thread", one.particle_steps_per_s);
  if (base_timings.size() > 1) {
    std::printf(", %.3g on %d threads (speed-up %.2f)", both.particle_steps_per_s, both.threads,
                both.particle_steps_per_s / one.particle_steps_per_s);
  }
  std::printf("; bench/vs_liggghts.sh measures LIGGGHTS beside it\n");
  std::fflush(stdout);

  if (!flags.sizes.empty()) {
    SlabSpec tile = base;
    tile.particles = flags.tile;
    Result<SettledBed> tiled = Settle(tile, flags, all);
    if (!tiled.ok()) {
      std::fprintf(stderr, "settling the %lld-sphere tile failed: %s\n", static_cast<long long>(flags.tile),
                   tiled.status().message().c_str());
      return 1;
    }
    std::printf("scaling (all %d threads, beds of copies of the %lld-sphere tile along the periodic depth%s; "
                "cost per particle-step relative to the %lld-particle bed, linear within +-%.0f%%):\n",
                all, static_cast<long long>(flags.tile), flags.resort ? ", re-sorted into cell order" : "",
                static_cast<long long>(base.particles), 100 * kLinearTolerance);
    bool linear = true;
    std::string row;
    for (int64_t n : flags.sizes) {
      SlabSpec spec;
      Result<SimulationState> state = Tiled(tile, tiled->state, static_cast<int>(n / flags.tile), flags, all, &spec);
      if (!state.ok()) {
        std::fprintf(stderr, "tiling %lld failed: %s\n", static_cast<long long>(n), state.status().message().c_str());
        return 1;
      }
      Result<Timing> t = TimeBed(spec, state.value(), flags, all);
      if (!t.ok()) {
        std::fprintf(stderr, "timing %lld failed: %s\n", static_cast<long long>(n), t.status().message().c_str());
        return 1;
      }
      PrintTiming(t.value(), flags);
      const double ratio = t->ns_per_particle_step / both.ns_per_particle_step;
      const bool ok = std::abs(ratio - 1.0) <= kLinearTolerance;
      linear &= ok;
      std::printf("    cost ratio %lld / %lld: %.2f %s\n", static_cast<long long>(n),
                  static_cast<long long>(base.particles), ratio, ok ? "(linear)" : "(OUTSIDE +-30%)");
      char cell[96];
      std::snprintf(cell, sizeof cell, " %lld: %.1f ns (%.2f), %.0f B |", static_cast<long long>(n),
                    t->ns_per_particle_step, ratio, t->bytes_per_particle);
      row += cell;
      std::fflush(stdout);
    }
    std::printf("scaling row (ns/particle-step (ratio to %lld: %.1f ns), bytes/particle): |%s\n",
                static_cast<long long>(base.particles), both.ns_per_particle_step, row.c_str());
    std::printf("scaling: %s\n", linear ? "linear within +-30%" : "NOT linear within +-30%");
  }
  std::printf("total benchmark time %.1f s\n", Seconds(start));
  return 0;
}

}  // namespace
}  // namespace hxdem::bench

int main(int argc, char** argv) {
  hxdem::Result<hxdem::bench::BenchFlags> flags = hxdem::bench::ParseBenchFlags(argc, argv);
  if (!flags.ok()) {
    std::fprintf(stderr, "hxdem-bench: %s\n", flags.status().message().c_str());
    return 2;
  }
  if (flags->help) {
    std::fputs(hxdem::bench::BenchUsage().c_str(), stdout);
    return 0;
  }
  return hxdem::bench::Run(flags.value());
}
