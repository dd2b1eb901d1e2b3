#include "bench_flags.h"

#include <charconv>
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

Status ParseSeconds(std::string_view flag, std::string_view text, double* out) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !(v > 0.0)) {
    return Status::InvalidArgument(std::string(flag) + ": expected a time > 0 in seconds, got '" + s + "'");
  }
  *out = v;
  return Status::Ok();
}

Status ParseSizes(std::string_view text, std::vector<int64_t>* out) {
  out->clear();
  while (!text.empty()) {
    const size_t comma = text.find(',');
    int64_t n = 0;
    if (Status s = ParseInt("--sizes", text.substr(0, comma), 100, &n); !s.ok()) return s;
    out->push_back(n);
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return Status::Ok();  // an empty list skips the sweep
}

}  // namespace

std::string BenchUsage() {
  return "usage: hxdem-bench [--quick] [--steps N] [--sizes N1,N2,...] [--threads N]\n"
         "                   [--repeats N] [--base N] [--settle S]\n"
         "  --steps N         timed steps per repetition (default 2000)\n"
         "  --sizes list      particle counts of the scaling sweep (default 5000,20000,80000;\n"
         "                    empty to skip)\n"
         "  --threads N       thread count of the 'all threads' figures (default: all cores)\n"
         "  --repeats N       timings per figure, median quoted (default 3)\n"
         "  --base N          particles in the reference bed (default 12000)\n"
         "  --settle S        settling time simulated for every bed [s] (default 0.3)\n"
         "  --quick           smoke run: 3000 particles, sizes 1500,6000, 200 steps, 1 repeat,\n"
         "                    0.08 s settling\n";
}

Result<BenchFlags> ParseBenchFlags(int argc, const char* const* argv) {
  BenchFlags f;
  // --quick first, so explicit flags override its values wherever they appear.
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == "--quick") {
      f.quick = true;
      f.base_particles = 3000;
      f.sizes = {1500, 6000};
      f.steps = 200;
      f.repeats = 1;
      f.settle_s = 0.08;
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string_view a(argv[i]);
    if (a == "--quick") continue;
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
    } else if (a == "--settle") {
      s = ParseSeconds(a, v, &f.settle_s);
    } else {
      return Status::InvalidArgument(std::string(a) + ": unknown flag\n" + BenchUsage());
    }
    if (!s.ok()) return s;
  }
  return f;
}

}  // namespace hxdem::bench
