// hxdem-bench: throughput of the DEM engine on a settled paper-case bed.
//
// 1. Settle a 12,000-sphere slab (3.0 m x 0.2 m, periodic depth) once, at a
//    larger time step (0.2 Rayleigh time) than the timed runs.
// 2. Time `steps` steps at dt = 2e-5 s on one thread and on all threads,
//    restoring the settled state before each of `repeats` repetitions; quote
//    the median.
// 3. Repeat for the sweep sizes (slab width scaled with N, same height) on all
//    threads and report each cost per particle-step as a ratio to the base
//    bed's: a linear-cost engine stays within +-30%.
// Prints figures only; exit status 0 unless a setup step fails (2 for bad
// flags).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench_flags.h"
#include "slab_bed.h"

namespace hxdem::bench {
namespace {

// Reference throughputs [particle-steps/s] for this bed (the project's brief:
// LIGGGHTS-PUBLIC on the same 2-core machine) and the targets.
constexpr double kLigggtsOneCore = 3.9e6;
constexpr double kLigggtsBoth = 8.5e6;
constexpr double kTargetPerCore = 8e6;
constexpr double kTargetBoth = 1.6e7;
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
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Result<Timing> TimeBed(const SlabSpec& spec, const SimulationState& settled, const BenchFlags& flags,
                       int threads) {
  Result<std::unique_ptr<Simulation>> made = RestoredSlab(spec, settled, flags.dt, threads);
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
  return t;
}

Result<SettledBed> Settle(const SlabSpec& spec, const BenchFlags& flags, int threads) {
  Result<SettledBed> bed = SettleSlab(spec, flags.settle_s, flags.settle_dt_fraction, threads);
  if (!bed.ok()) return bed;
  std::printf("settled %7lld particles (%.2f m slab): %lld steps of %.3g s = %.3f s simulated in %.1f s wall; "
              "KE %.3g J, max speed %.3f m/s\n",
              static_cast<long long>(spec.particles), spec.width(), static_cast<long long>(bed->steps),
              bed->dt, bed->simulated_s, bed->wall_s, bed->kinetic_energy, bed->max_speed);
  std::fflush(stdout);
  return bed;
}

void PrintTiming(const Timing& t, const BenchFlags& flags) {
  std::printf("  %7lld particles, %2d thread(s): %.3g particle-steps/s, %.1f ns/particle-step "
              "(median of %d x %lld steps: %.2f s), %lld neighbour builds, %.2f contacts/particle, "
              "%.2f list pairs/particle\n",
              static_cast<long long>(t.particles), t.threads, t.particle_steps_per_s, t.ns_per_particle_step,
              flags.repeats, static_cast<long long>(flags.steps), t.median_s, static_cast<long long>(t.builds),
              t.coordination, t.list_entries);
  std::fflush(stdout);
}

int Run(const BenchFlags& flags) {
  const auto start = std::chrono::steady_clock::now();
  const int all = flags.threads > 0 ? flags.threads : omp_get_num_procs();
  std::printf("hxdem-bench%s: paper-case bed, d = 40 mm, periodic depth 0.2 m, dt = %.3g s, "
              "Hertz-Mindlin + history + constant-torque rolling; %d core(s), all = %d thread(s)\n",
              flags.quick ? " (quick)" : "", flags.dt, omp_get_num_procs(), all);

  SlabSpec base;
  base.particles = flags.base_particles;
  Result<SettledBed> bed = Settle(base, flags, all);
  if (!bed.ok()) {
    std::fprintf(stderr, "settling failed: %s\n", bed.status().message().c_str());
    return 1;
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
  std::printf("reference: LIGGGHTS-PUBLIC ~%.2g particle-steps/s on 1 core, %.2g on both; target %.2g per "
              "core, %.2g on both\n",
              kLigggtsOneCore, kLigggtsBoth, kTargetPerCore, kTargetBoth);
  std::printf("hxdem: %.3g on 1 thread (%.2fx LIGGGHTS, %.0f%% of target)", one.particle_steps_per_s,
              one.particle_steps_per_s / kLigggtsOneCore, 100.0 * one.particle_steps_per_s / kTargetPerCore);
  if (base_timings.size() > 1) {
    std::printf("; %.3g on %d threads (%.2fx LIGGGHTS on both, %.0f%% of target; speed-up %.2f)",
                both.particle_steps_per_s, all, both.particle_steps_per_s / kLigggtsBoth,
                100.0 * both.particle_steps_per_s / kTargetBoth,
                both.particle_steps_per_s / one.particle_steps_per_s);
  }
  std::printf("\n");
  std::fflush(stdout);

  if (!flags.sizes.empty()) {
    std::printf("scaling (all %d threads, cost per particle-step relative to %lld particles, linear "
                "within +-%.0f%%):\n",
                all, static_cast<long long>(base.particles), 100 * kLinearTolerance);
    bool linear = true;
    for (int64_t n : flags.sizes) {
      SlabSpec spec = base;
      spec.particles = n;
      Result<SettledBed> b = Settle(spec, flags, all);
      if (!b.ok()) {
        std::fprintf(stderr, "settling %lld failed: %s\n", static_cast<long long>(n), b.status().message().c_str());
        return 1;
      }
      Result<Timing> t = TimeBed(spec, b->state, flags, all);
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
      std::fflush(stdout);
    }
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
