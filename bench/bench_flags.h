// Command-line flags of hxdem-bench.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hxdem/common/status.h"
#include "hxdem/contact_options.h"
#include "hxdem/simulation.h"

namespace hxdem::bench {

struct BenchFlags {
  int64_t base_particles = 12000;  // the reference bed (3.0 m x 0.2 m slab)
  std::vector<int64_t> sizes = {5000, 20000, 80000, 320000};  // scaling sweep
  int64_t tile = 5000;             // sweep beds are copies of this settled bed
  int64_t steps = 2000;            // timed steps per repetition
  int repeats = 3;                 // timings per figure; the median is quoted
  int threads = 0;                 // "all threads" count; 0: omp_get_num_procs()
  double settle_max_s = 4.0;       // give up settling after this simulated time [s]
  double rest_speed = 0.01;        // at rest: every sphere slower than this [m/s]
  double rest_ke = 1e-7;           // at rest: kinetic energy per sphere below this [J]
  double settle_dt_fraction = 0.2; // of the Rayleigh time, while settling
  double dt = 2e-5;                // timing time step [s]
  std::string bed;                 // --bed: time this bed file instead
  bool scalar_kernel = false;      // SimulationOptions::scalar_pair_kernel
  ThreadedStep step = SimulationOptions{}.threaded_step;  // --step: SimulationOptions::threaded_step
  // --rolling: the timed runs' rolling model. Unset: cdt with --bed (the
  // model bench/liggghts/ runs, so vs_liggghts.sh compares like for like),
  // constant torque otherwise. Settling always uses constant torque (its
  // stick limit brings a bed to rest; cdt has none).
  bool rolling_set = false;
  RollingModel rolling = RollingModel::kConstantTorque;
  std::vector<int64_t> bed_copies; // --bed-copies: scaling with copies of the --bed bed
  // --resort: every timed bed (the reference bed, the --bed bed, the tiled
  // ones) re-sorted into the engine's cell order before timing, as a run's
  // periodic re-sort leaves a bed; without it each keeps the order it was
  // made or read in (every copy of a tiled bed the tile's own order).
  bool resort = false;
  bool quick = false;
  bool help = false;
};

// Parses --steps N, --sizes a,b,c, --tile N, --threads N, --repeats N,
// --base N, --settle-max S, --rest-speed V, --rest-ke J, --dt S, --bed FILE,
// --scalar-kernel, --step PATH, --rolling MODEL, --bed-copies a,b,c, --resort, --quick, --help. --quick replaces the defaults by a small smoke run (under
// a minute); explicit flags still apply after it.
Result<BenchFlags> ParseBenchFlags(int argc, const char* const* argv);

std::string BenchUsage();

// The timed runs' rolling model: flags.rolling if --rolling was given, else
// cdt with --bed and constant torque without.
RollingModel TimedRollingModel(const BenchFlags& flags);

// "cdt", "constant", "epsd", "none" (as --rolling spells them; "literal" for
// the constant torque without stick limit).
const char* RollingName(RollingModel m);

}  // namespace hxdem::bench
