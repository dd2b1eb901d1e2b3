// hxdem-cache-probe: how much cache and memory speed this machine gives one
// thread right now. A step's cost per particle depends on whether the bed's
// arrays stay in the cache (bench/README.md, "cost against size"), and a VM
// may get far less of the L3 than lscpu names, and a varying share of it, when
// other guests use it. Quote this beside any scaling row.
//
// Prints, for each working set from 64 KB to 256 MB:
//  - latency: ns per dependent load of a random cyclic walk over the set's
//    64-byte lines (each load's address is the previous load's value, so no
//    two are in flight: the cache level that holds the set, or DRAM);
//  - triad: GB/s of a = b + 1.5 c over three arrays that fill the set
//    (24 bytes moved an element, counted as read b, c and write a), best of
//    the passes.
// Usage: hxdem-cache-probe [--max-mb 256] [--passes 3]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

double Seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ns per load of a random cyclic walk over `bytes` of 64-byte lines.
double WalkLatency(size_t bytes) {
  const size_t lines = std::max<size_t>(bytes / 64, 2);
  struct alignas(64) Line {
    uint64_t next;
    char pad[56];
  };
  std::vector<Line> buf(lines);
  std::vector<uint64_t> order(lines);
  std::iota(order.begin(), order.end(), uint64_t{0});
  std::mt19937_64 rng(42);
  std::shuffle(order.begin() + 1, order.end(), rng);
  for (size_t k = 0; k < lines; ++k) buf[order[k]].next = order[(k + 1) % lines];
  uint64_t p = 0;
  for (size_t k = 0; k < lines; ++k) p = buf[p].next;  // warm: the set in its cache level
  const size_t loads = std::max<size_t>(4 * lines, size_t{4} << 20);
  const double t0 = Seconds();
  for (size_t k = 0; k < loads; ++k) p = buf[p].next;
  const double t = Seconds() - t0;
  if (p == lines) std::puts("");  // keeps the walk
  return t / static_cast<double>(loads) * 1e9;
}

// Best GB/s of a = b + 1.5 c over three arrays of bytes / 3 together.
double Triad(size_t bytes, int passes) {
  const size_t n = std::max<size_t>(bytes / 3 / sizeof(double), 64);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const int sweeps = static_cast<int>(std::max<size_t>(1, (size_t{256} << 20) / (24 * n)));
  double best = 0.0;
  for (int pass = 0; pass < passes; ++pass) {
    const double t0 = Seconds();
    for (int s = 0; s < sweeps; ++s) {
      double* const pa = a.data();
      const double* const pb = b.data();
      const double* const pc = c.data();
      for (size_t i = 0; i < n; ++i) pa[i] = pb[i] + 1.5 * pc[i];
      b[s % n] = a[(s + 1) % n];  // each sweep depends on the last
    }
    const double t = Seconds() - t0;
    best = std::max(best, 24.0 * static_cast<double>(n) * sweeps / t / 1e9);
  }
  if (a[n / 2] == -1.0) std::puts("");
  return best;
}

constexpr const char* kUsage =
    "usage: hxdem-cache-probe [--max-mb N] [--passes N]\n"
    "  --max-mb N   largest working set, MB (from 64 KB, doubling; default 256)\n"
    "  --passes N   triad passes, the best quoted (default 3)\n";

int Usage(const std::string& why) {
  std::fprintf(stderr, "hxdem-cache-probe: %s\n%s", why.c_str(), kUsage);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  size_t max_mb = 256;
  int passes = 3;
  for (int a = 1; a < argc; ++a) {
    const std::string flag = argv[a];
    if (flag == "--help" || flag == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (flag != "--max-mb" && flag != "--passes") return Usage("unknown flag " + flag);
    if (a + 1 >= argc) return Usage("missing value after " + flag);
    char* end = nullptr;
    const long v = std::strtol(argv[++a], &end, 10);
    if (*end != '\0' || v < 1 || v > 65536) {
      return Usage(flag + " needs an integer from 1 to 65536, got '" + argv[a] + "'");
    }
    if (flag == "--max-mb") {
      max_mb = static_cast<size_t>(v);
    } else {
      passes = static_cast<int>(v);
    }
  }
  std::printf("# working set, latency [ns a dependent load], triad [GB/s]\n");
  for (size_t kb = 64; kb <= max_mb * 1024; kb *= 2) {
    const size_t bytes = kb * 1024;
    std::printf("cache-probe: set_kb=%zu latency_ns=%.1f triad_gbs=%.1f\n", kb, WalkLatency(bytes),
                Triad(bytes, passes));
    std::fflush(stdout);
  }
  return 0;
}
