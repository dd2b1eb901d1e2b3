#include "bench/bench_flags.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string_view>

namespace hxdem::bench {

namespace {

Status ParseInt(std::string_view flag, std::string_view text, int64_t min, int64_t* out) {
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < min) {
    return Status::InvalidArgument(std::string(flag) + ": expected an integer >= " + std::to_string(min) +
                                   ", got '" + std::string(text) + "'");
  }
  *out = v;
  return Status::Ok();
}

Status ParsePositive(std::string_view flag, std::string_view text, const char* what, double* out) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !(v > 0.0) || !std::isfinite(v)) {
    return Status::InvalidArgument(std::string(flag) + ": expected " + what + " > 0, got '" + s + "'");
  }
  *out = v;
  return Status::Ok();
}

Status ParseSizes(std::string_view text, std::vector<int64_t>* out) {
  out->clear();
  while (!text.empty()) {
    const size_t comma = text.find(',');
    int64_t n = 0;
    if (Status s = ParseInt("--sizes", text.substr(0, comma), 1, &n); !s.ok()) return s;
    out->push_back(n);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return Status::Ok();  // an empty list skips the sweep
}

}  // namespace

std::string BenchUsage() {
  return "usage: hxdem-bench [--quick] [--steps N] [--sizes N1,N2,...] [--tile N] [--threads N]\n"
         "                   [--repeats N] [--base N] [--settle-max S] [--rest-speed V] [--rest-ke J]\n"
         "                   [--dt S] [--bed FILE]\n"
         "                   [--bed-copies N1,N2,...] [--resort]\n"
         "                   [--scalar-kernel] [--step auto|sweep|two-phase]\n"
         "                   [--rolling cdt|constant|epsd|none]\n"
         "  --steps N         timed steps per repetition (default 2000)\n"
         "  --sizes list      particle counts of the scaling sweep, multiples of --tile\n"
         "                    (default 5000,20000,80000,320000; empty to skip)\n"
         "  --tile N          the sweep's beds are copies of one settled bed of N spheres\n"
         "                    along the periodic depth (default 5000)\n"
         "  --threads N       thread count of the 'all threads' figures (default: all cores)\n"
         "  --repeats N       timings per figure, median quoted (default 3)\n"
         "  --base N          particles in the reference bed (default 12000)\n"
         "  --settle-max S    settle each bed until at rest, for at most S s simulated (default 4)\n"
         "  --rest-speed V    at rest: every sphere slower than V m/s (default 0.01)\n"
         "  --rest-ke J       at rest: kinetic energy below J joule per sphere (default 1e-7)\n"
         "  --dt S            time step of the timed runs [s] (default 2e-5)\n"
         "  --bed FILE        time the bed in FILE instead (lines 'id x y z radius', SI; the\n"
         "                    12,000-sphere slab of bench/vs_liggghts.sh): --steps steps on\n"
         "                    exactly --threads threads, --repeats times from the bed as read\n"
         "  --bed-copies list with --bed: also time beds of that many copies of it side by side\n"
         "                    along the periodic depth (e.g. 1,2,8,26), on --threads threads,\n"
         "                    with each one's cost per particle-step relative to one copy\n"
         "  --resort          re-sort every timed bed (the reference bed, the --bed bed, the\n"
         "                    tiled ones) into the engine's cell order before timing, as a\n"
         "                    run's periodic re-sort leaves a bed (default: the order they\n"
         "                    were made or read in; a bed at rest never re-sorts)\n"
         "  --scalar-kernel   use the scalar pair kernel (the vectorised one gives bitwise the\n"
         "                    same results; this measures what it gains)\n"
         "  --step PATH       how several threads step (bitwise the same results): two-phase\n"
         "                    (the engine's default: blocks shared dynamically, two\n"
         "                    synchronisations a step), sweep (each thread its own range, one\n"
         "                    a step) or auto (sweep where the two-phase step's partner slots\n"
         "                    would take 16 MB or more and the sweep defers at most 5 % of\n"
         "                    the spheres)\n"
         "  --rolling MODEL   rolling friction of the timed runs: cdt (LIGGGHTS's, per pair;\n"
         "                    the default with --bed), constant (own-spin constant torque with\n"
         "                    stick limit; the default without --bed), epsd or none. Settling\n"
         "                    always uses constant\n"
         "  --quick           smoke run: 3000 particles, tile 1500, sizes 1500,6000, 200 steps,\n"
         "                    1 repeat\n";
}

Result<BenchFlags> ParseBenchFlags(int argc, const char* const* argv) {
  BenchFlags f;
  // --quick first, so explicit flags override its values wherever they appear.
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--quick") {
      f.quick = true;
      f.base_particles = 3000;
      f.sizes = {1500, 6000};
      f.tile = 1500;
      f.steps = 200;
      f.repeats = 1;
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string_view a(argv[i]);
    if (a == "--quick") continue;
    if (a == "--scalar-kernel") {
      f.scalar_kernel = true;
      continue;
    }
    if (a == "--resort") {
      f.resort = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      f.help = true;
      continue;
    }
    if (i + 1 >= argc) {
      return Status::InvalidArgument(std::string(a) + ": unknown flag or missing value\n" + BenchUsage());
    }
    const std::string_view v(argv[++i]);
    int64_t n = 0;
    Status s;
    if (a == "--steps") {
      s = ParseInt(a, v, 1, &f.steps);
    } else if (a == "--sizes") {
      s = ParseSizes(v, &f.sizes);
    } else if (a == "--threads") {
      s = ParseInt(a, v, 1, &n);
      f.threads = static_cast<int>(n);
    } else if (a == "--repeats") {
      s = ParseInt(a, v, 1, &n);
      f.repeats = static_cast<int>(n);
    } else if (a == "--base") {
      s = ParseInt(a, v, 100, &f.base_particles);
    } else if (a == "--tile") {
      s = ParseInt(a, v, 100, &f.tile);
    } else if (a == "--settle-max") {
      s = ParsePositive(a, v, "a time in seconds", &f.settle_max_s);
    } else if (a == "--rest-speed") {
      s = ParsePositive(a, v, "a speed in m/s", &f.rest_speed);
    } else if (a == "--rest-ke") {
      s = ParsePositive(a, v, "an energy in J", &f.rest_ke);
    } else if (a == "--dt") {
      s = ParsePositive(a, v, "a time step in seconds", &f.dt);
    } else if (a == "--bed-copies") {
      s = ParseSizes(v, &f.bed_copies);
      for (int64_t c : f.bed_copies) {
        if (c < 1 || c > 1000) s = Status::InvalidArgument("--bed-copies: each count must lie in [1, 1000]");
      }
    } else if (a == "--rolling") {
      f.rolling_set = true;
      if (v == "cdt") {
        f.rolling = RollingModel::kCdt;
      } else if (v == "constant") {
        f.rolling = RollingModel::kConstantTorque;
      } else if (v == "epsd") {
        f.rolling = RollingModel::kEpsd;
      } else if (v == "none") {
        f.rolling = RollingModel::kNone;
      } else {
        s = Status::InvalidArgument("--rolling: expected cdt, constant, epsd or none, got '" + std::string(v) +
                                    "'");
      }
    } else if (a == "--step") {
      if (v == "auto") {
        f.step = ThreadedStep::kAuto;
      } else if (v == "sweep") {
        f.step = ThreadedStep::kSweep;
      } else if (v == "two-phase") {
        f.step = ThreadedStep::kTwoPhase;
      } else {
        s = Status::InvalidArgument("--step: expected auto, sweep or two-phase, got '" + std::string(v) + "'");
      }
    } else if (a == "--bed") {
      f.bed = std::string(v);
      if (f.bed.empty()) s = Status::InvalidArgument("--bed: expected a file name");
    } else {
      return Status::InvalidArgument(std::string(a) + ": unknown flag\n" + BenchUsage());
    }
    if (!s.ok()) return s;
  }
  for (int64_t n : f.sizes) {
    if (n % f.tile != 0) {
      return Status::InvalidArgument("--sizes: " + std::to_string(n) + " is not a multiple of the tile (" +
                                     std::to_string(f.tile) + " spheres): change --sizes or --tile");
    }
  }
  return f;
}

RollingModel TimedRollingModel(const BenchFlags& flags) {
  if (flags.rolling_set) return flags.rolling;
  return flags.bed.empty() ? RollingModel::kConstantTorque : RollingModel::kCdt;
}

const char* RollingName(RollingModel m) {
  switch (m) {
    case RollingModel::kConstantTorque:
      return "constant";
    case RollingModel::kConstantTorqueLiteral:
      return "literal";
    case RollingModel::kCdt:
      return "cdt";
    case RollingModel::kEpsd:
      return "epsd";
    case RollingModel::kNone:
      return "none";
  }
  return "?";
}

}  // namespace hxdem::bench
