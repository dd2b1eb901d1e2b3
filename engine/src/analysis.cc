#include "hxdem/analysis.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace hxdem {

namespace {

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr double kGlX[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                            -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                            0.7966664774136267,  0.9602898564975363};
constexpr double kGlW[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                            0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                            0.2223810344533745, 0.1012285362903763};

// Integral of the chord 2 sqrt(rho^2 - s^2) from -rho to s (clamped).
double ChordIntegral(double s, double rho) {
  if (s <= -rho) return 0.0;
  if (s >= rho) return M_PI * rho * rho;
  return s * std::sqrt(rho * rho - s * s) + rho * rho * std::asin(s / rho) + 0.5 * M_PI * rho * rho;
}

// Area of the disc of radius rho (centre at 0) between x = a and x = b.
double DiscStripArea(double a, double b, double rho) {
  return ChordIntegral(b, rho) - ChordIntegral(a, rho);
}

}  // namespace

double SphereRectVolume(const Vec3& c, double r, const Rect& rect) {
  if (rect.x1 <= c[0] - r || rect.x0 >= c[0] + r || rect.z1 <= c[2] - r || rect.z0 >= c[2] + r) {
    return 0.0;
  }
  const double a = rect.x0 - c[0], b = rect.x1 - c[0];
  const bool x_inside = a <= -r && b >= r;
  if (x_inside && rect.z0 <= c[2] - r && rect.z1 >= c[2] + r) return 4.0 / 3.0 * M_PI * r * r * r;
  // Substituting z - zc = r sin(t) makes the integrand smooth except where the
  // slice circle touches a vertical edge (cos t = |edge| / r): split there.
  const double ta = std::asin(std::clamp((rect.z0 - c[2]) / r, -1.0, 1.0));
  const double tb = std::asin(std::clamp((rect.z1 - c[2]) / r, -1.0, 1.0));
  double cuts[6] = {ta, 0, 0, 0, 0, 0};
  bool tangent[6] = {false, false, false, false, false, false};  // a slice circle touches an edge there
  int nc = 1;
  for (double e : {a, b}) {
    if (std::abs(e) < r) {
      const double t = std::acos(std::abs(e) / r);
      for (double s : {-t, t}) {
        if (s > ta && s < tb) {
          tangent[nc] = true;
          cuts[nc++] = s;
        }
      }
    }
  }
  cuts[nc++] = tb;
  // Insertion sort of at most 6 values (std::sort trips -Warray-bounds here).
  for (int i = 1; i < nc; ++i) {
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) {
      std::swap(cuts[j], cuts[j - 1]);
      std::swap(tangent[j], tangent[j - 1]);
    }
  }
  // Antiderivative of the whole-disc slice volume pi r^3 cos^3 t.
  auto whole = [r](double t) {
    const double s = std::sin(t);
    return M_PI * r * r * r * (s - s * s * s / 3.0);
  };
  double volume = 0.0;
  for (int k = 0; k + 1 < nc; ++k) {
    const double lo = cuts[k], hi = cuts[k + 1];
    if (hi <= lo) continue;
    const double rho_mid = r * std::cos(0.5 * (lo + hi));
    if (a <= -rho_mid && b >= rho_mid) {  // the disc slices lie inside [a, b]
      volume += whole(hi) - whole(lo);
      continue;
    }
    // Where a slice circle touches an edge the integrand behaves like
    // |t - t*|^(3/2). The panel is cut in three; on a piece that ends at such
    // a point t = t* -+ L u^2 turns it into u^3 times a smooth function, which
    // Gauss-Legendre integrates to rounding.
    constexpr int kPieces = 3;
    const double len = (hi - lo) / kPieces;
    double sum = 0.0;
    for (int piece = 0; piece < kPieces; ++piece) {
      const double p0 = lo + piece * len;
      const bool at_lo = piece == 0 && tangent[k];
      const bool at_hi = piece == kPieces - 1 && tangent[k + 1];
      for (int q = 0; q < 8; ++q) {
        const double u = 0.5 * (1.0 + kGlX[q]);
        double t = p0 + len * u, jac = len;
        if (at_lo) {
          t = p0 + len * u * u;
          jac = 2.0 * len * u;
        } else if (at_hi) {
          t = p0 + len - len * u * u;
          jac = 2.0 * len * u;
        }
        const double rho = r * std::cos(t);
        sum += kGlW[q] * DiscStripArea(a, b, rho) * rho * jac;  // dz = r cos t dt = rho dt
      }
    }
    volume += 0.5 * sum;
  }
  return volume;
}

double DiscRectArea(double cx, double cz, double r, const Rect& rect) {
  // u = x - cx; the disc spans z - cz in [-h(u), h(u)], h = sqrt(r^2 - u^2).
  const double a = std::max(rect.x0 - cx, -r), b = std::min(rect.x1 - cx, r);
  const double lo = rect.z0 - cz, hi = rect.z1 - cz;
  if (!(a < b) || !(lo < hi) || hi <= -r || lo >= r) return 0.0;
  auto h = [r](double u) { return std::sqrt(std::max(0.0, r * r - u * u)); };
  // Integral of h from 0 to u.
  auto chord = [r, &h](double u) { return 0.5 * (u * h(u) + r * r * std::asin(std::clamp(u / r, -1.0, 1.0))); };
  // Between the u where h or -h crosses lo or hi, the part of the chord in
  // [lo, hi] is min(hi, h) - max(lo, -h) with the same branch throughout.
  double cuts[6] = {a, b, 0, 0, 0, 0};
  int nc = 2;
  for (double e : {lo, hi}) {
    if (std::abs(e) < r) {
      const double w = h(e);
      for (double s : {-w, w}) {
        if (s > a && s < b) cuts[nc++] = s;
      }
    }
  }
  for (int i = 1; i < nc; ++i) {  // insertion sort of at most 6 values
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  }
  double area = 0.0;
  for (int k = 0; k + 1 < nc; ++k) {
    const double u0 = cuts[k], u1 = cuts[k + 1];
    if (!(u1 > u0)) continue;
    const double hm = h(0.5 * (u0 + u1));
    if (!(std::min(hi, hm) > std::max(lo, -hm))) continue;  // the chord misses [lo, hi] here
    const double chord_part = chord(u1) - chord(u0);
    const double top = hi < hm ? hi * (u1 - u0) : chord_part;       // integral of min(hi, h)
    const double bottom = lo > -hm ? lo * (u1 - u0) : -chord_part;  // integral of max(lo, -h)
    area += top - bottom;
  }
  return area;
}

double BedSurfaceHeight(const ParticleStore& p, double width, double column_width) {
  // 1e-9: a width that is a whole number of columns (0.6 / 0.2) must not lose
  // one to rounding.
  const int n = std::max(1, static_cast<int>(std::floor(width / column_width * (1.0 + 1e-9))));
  std::vector<double> top(n, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < p.size(); ++i) {
    const double x = p.x[i][0];
    if (!(x >= 0.0 && x <= width)) continue;
    const int k = std::min(n - 1, static_cast<int>(x / width * n));
    top[k] = std::max(top[k], p.x[i][2] + p.radius[i]);
  }
  return *std::min_element(top.begin(), top.end());
}

double BatchMeansError(const std::vector<double>& x, int batches) {
  const std::vector<double> ones(x.size(), 1.0);
  return RatioBatchMeansError(x, ones, batches);
}

double RatioBatchMeansError(const std::vector<double>& num, const std::vector<double>& den, int batches) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const size_t n = num.size();
  const size_t nb = std::min<size_t>(batches > 0 ? static_cast<size_t>(batches) : 0, n);
  if (nb < 2 || den.size() != n) return nan;
  std::vector<double> bn(nb, 0.0), bd(nb, 0.0);
  double sn = 0.0, sd = 0.0;
  for (size_t k = 0; k < n; ++k) {
    const size_t b = k * nb / n;
    bn[b] += num[k];
    bd[b] += den[k];
    sn += num[k];
    sd += den[k];
  }
  if (!(sd > 0.0)) return nan;
  const double whole = sn / sd;
  double ss = 0.0;
  size_t used = 0;
  for (size_t b = 0; b < nb; ++b) {
    if (!(bd[b] > 0.0)) continue;
    const double r = bn[b] / bd[b] - whole;
    ss += r * r;
    ++used;
  }
  if (used < 2) return nan;
  return std::sqrt(ss / (used - 1) / used);
}

int ErrorBatches(int64_t samples, double duration, double correlation_time) {
  if (samples < 2) return 0;
  double fit = static_cast<double>(kMaxErrorBatches);
  // 1e-9: a window of exactly k correlation times makes k batches.
  if (correlation_time > 0) fit = std::floor(duration / correlation_time * (1.0 + 1e-9));
  return static_cast<int>(std::min<double>({fit, static_cast<double>(kMaxErrorBatches), static_cast<double>(samples)}));
}

FieldAccumulator::FieldAccumulator(int nx, int nz, double x0, double z0, double dx, double dz,
                                   double depth)
    : nx_(nx), nz_(nz), x0_(x0), z0_(z0), dx_(dx), dz_(dz), depth_(depth),
      m_(size_t(nx) * nz, 0.0), mvx_(m_.size(), 0.0), mvz_(m_.size(), 0.0), vol_(m_.size(), 0.0) {}

void FieldAccumulator::Sample(const ParticleStore& p, double velocity_scale) {
  // Overlaps are computed in parallel into per-particle slots, then summed
  // serially in particle order: the result does not depend on the thread
  // count. Each particle gets as many slots as the cells its bounding box
  // touches (CSR offsets), so any cell size is exact: no sphere's overlaps are
  // dropped however fine the grid. (An earlier fixed 16 slots per particle
  // lost volume in cells finer than about d/3.)
  const int64_t n = static_cast<int64_t>(p.size());
  auto range = [&](int64_t i, int& ix0, int& ix1, int& iz0, int& iz1) {
    const Vec3& x = p.x[i];
    const double r = p.radius[i];
    ix0 = std::max(0, static_cast<int>(std::floor((x[0] - r - x0_) / dx_)));
    ix1 = std::min(nx_ - 1, static_cast<int>(std::floor((x[0] + r - x0_) / dx_)));
    iz0 = std::max(0, static_cast<int>(std::floor((x[2] - r - z0_) / dz_)));
    iz1 = std::min(nz_ - 1, static_cast<int>(std::floor((x[2] + r - z0_) / dz_)));
  };
  std::vector<int64_t> start(size_t(n) + 1, 0);
  for (int64_t i = 0; i < n; ++i) {
    int ix0, ix1, iz0, iz1;
    range(i, ix0, ix1, iz0, iz1);
    const int64_t cells = (ix1 >= ix0 && iz1 >= iz0) ? int64_t(ix1 - ix0 + 1) * (iz1 - iz0 + 1) : 0;
    start[i + 1] = start[i] + cells;
  }
  std::vector<int32_t> cell(static_cast<size_t>(start[n]), -1);
  std::vector<double> vol(cell.size(), 0.0);
#pragma omp parallel for schedule(dynamic, 512) num_threads(threads_ > 0 ? threads_ : omp_get_max_threads())
  for (int64_t i = 0; i < n; ++i) {
    int ix0, ix1, iz0, iz1;
    range(i, ix0, ix1, iz0, iz1);
    int64_t s = start[i];
    for (int kz = iz0; kz <= iz1; ++kz) {
      for (int kx = ix0; kx <= ix1; ++kx, ++s) {
        const Rect rc{x0_ + kx * dx_, x0_ + (kx + 1) * dx_, z0_ + kz * dz_, z0_ + (kz + 1) * dz_};
        const double v = SphereRectVolume(p.x[i], p.radius[i], rc);
        if (v <= 0.0) continue;  // a corner of the bounding box the sphere misses: slot stays -1
        cell[s] = kz * nx_ + kx;
        vol[s] = v;
      }
    }
  }
  for (int64_t i = 0; i < n; ++i) {
    const double density = 1.0 / (p.inv_mass[i] * (4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3)));
    for (int64_t s = start[i]; s < start[i + 1]; ++s) {
      const int32_t c = cell[s];
      if (c < 0) continue;
      const double mw = density * vol[s];
      m_[c] += mw;
      mvx_[c] += mw * p.v[i][0] * velocity_scale;
      mvz_[c] += mw * p.v[i][2] * velocity_scale;
      vol_[c] += vol[s];
    }
  }
  ++samples_;
}

FieldGrid FieldAccumulator::Finish(double slow_threshold) const {
  FieldGrid g;
  g.nx = nx_;
  g.nz = nz_;
  g.x0 = x0_;
  g.z0 = z0_;
  g.dx = dx_;
  g.dz = dz_;
  g.samples = samples_;
  const size_t nc = m_.size();
  g.vx.assign(nc, 0.0);
  g.vz.assign(nc, 0.0);
  g.solid_fraction.assign(nc, 0.0);
  g.slow_cell.assign(nc, 0);
  const double cell_volume = dx_ * dz_ * depth_;
  double bulk_m = 0.0, bulk_mvz = 0.0;
  for (size_t c = 0; c < nc; ++c) {
    if (m_[c] > 0.0) {
      g.vx[c] = mvx_[c] / m_[c];
      g.vz[c] = mvz_[c] / m_[c];
    }
    g.solid_fraction[c] = samples_ > 0 ? vol_[c] / (cell_volume * samples_) : 0.0;
    if (g.solid_fraction[c] > 0.3) {
      bulk_m += m_[c];
      bulk_mvz += mvz_[c];
    }
  }
  const double bulk = bulk_m > 0.0 ? std::abs(bulk_mvz / bulk_m) : 0.0;
  for (size_t c = 0; c < nc; ++c) {
    g.slow_cell[c] = (m_[c] > 0.0 && std::abs(g.vz[c]) < (1.0 - slow_threshold) * bulk) ? 1 : 0;
  }
  return g;
}

AreaAccumulator::AreaAccumulator(std::vector<NamedArea> areas, double depth, double width,
                                 const std::vector<TubeSpec>& tubes)
    : areas_(std::move(areas)), depth_(depth), m_(areas_.size()), mvx_(areas_.size()),
      mvz_(areas_.size()), solid_(areas_.size()) {
  for (const NamedArea& a : areas_) {
    double s = 0.0;
    for (const Rect& r : a.rects) {
      const Rect in{std::max(r.x0, 0.0), std::min(r.x1, width), r.z0, r.z1};
      s += std::max(0.0, in.x1 - in.x0) * (in.z1 - in.z0);
      // Tubes do not overlap, so their parts inside add up. A tube that only
      // touches the rectangle (the default areas' own tube) gives exactly 0.
      for (const TubeSpec& t : tubes) s -= DiscRectArea(t.x, t.z, t.radius, in);
    }
    area_m2_.push_back(s);
  }
}

void AreaAccumulator::Sample(const ParticleStore& p, double velocity_scale) {
  const int64_t n = static_cast<int64_t>(p.size());
  const size_t na = areas_.size();
  // Per particle and area, volume inside; then a serial sum in particle order.
  std::vector<double> vol(size_t(n) * na, 0.0);
#pragma omp parallel for schedule(dynamic, 512) num_threads(threads_ > 0 ? threads_ : omp_get_max_threads())
  for (int64_t i = 0; i < n; ++i) {
    for (size_t a = 0; a < na; ++a) {
      double v = 0.0;
      for (const Rect& r : areas_[a].rects) v += SphereRectVolume(p.x[i], p.radius[i], r);
      vol[i * na + a] = v;
    }
  }
  std::vector<double> solid(na, 0.0), m(na, 0.0), mvx(na, 0.0), mvz(na, 0.0);
  for (int64_t i = 0; i < n; ++i) {
    const double density = 1.0 / (p.inv_mass[i] * (4.0 / 3.0 * M_PI * std::pow(p.radius[i], 3)));
    for (size_t a = 0; a < na; ++a) {
      const double v = vol[i * na + a];
      if (v <= 0.0) continue;
      m[a] += density * v;
      mvx[a] += density * v * p.v[i][0] * velocity_scale;
      mvz[a] += density * v * p.v[i][2] * velocity_scale;
      solid[a] += v;
    }
  }
  for (size_t a = 0; a < na; ++a) {
    m_[a].push_back(m[a]);
    mvx_[a].push_back(mvx[a]);
    mvz_[a].push_back(mvz[a]);
    solid_[a].push_back(area_m2_[a] > 0 ? solid[a] / (area_m2_[a] * depth_) : 0.0);
  }
}

namespace {

double Sum(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s;
}

}  // namespace

std::vector<RegionVelocity> AreaAccumulator::Velocities(int batches) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<RegionVelocity> out;
  for (size_t a = 0; a < areas_.size(); ++a) {
    RegionVelocity r;
    r.name = areas_[a].name;
    r.area = area_m2_[a];
    r.samples = static_cast<int64_t>(solid_[a].size());
    const double m = Sum(m_[a]);
    r.vx = r.vz = r.vx_std_error = r.vz_std_error = nan;
    if (m > 0.0) {
      r.vx = Sum(mvx_[a]) / m;
      r.vz = Sum(mvz_[a]) / m;
      r.vx_std_error = RatioBatchMeansError(mvx_[a], m_[a], batches);
      r.vz_std_error = RatioBatchMeansError(mvz_[a], m_[a], batches);
    }
    r.solid_fraction = solid_[a].empty() ? nan : Sum(solid_[a]) / solid_[a].size();
    r.solid_fraction_std_error = BatchMeansError(solid_[a], batches);
    out.push_back(r);
  }
  return out;
}

std::vector<VoidageResult> AreaAccumulator::Voidages(int batches) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<VoidageResult> out;
  for (size_t a = 0; a < areas_.size(); ++a) {
    const std::vector<double>& s = solid_[a];
    VoidageResult v;
    v.name = areas_[a].name;
    v.samples = static_cast<int64_t>(s.size());
    v.voidage = s.empty() ? nan : 1.0 - Sum(s) / s.size();
    v.std_error = BatchMeansError(s, batches);  // the error of 1 - mean is the mean's
    out.push_back(v);
  }
  return out;
}

std::vector<RtBin> RtProfile(const std::vector<TracerResidence>& tracers, const std::vector<double>& edges,
                             const std::vector<std::string>& labels, double stop_rt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<RtBin> bins;
  for (size_t b = 0; b + 1 < edges.size(); ++b) {
    RtBin bin;
    bin.label = b < labels.size() ? labels[b] : ("bin " + std::to_string(b + 1));
    bin.x0 = edges[b];
    bin.x1 = edges[b + 1];
    bin.min = std::numeric_limits<double>::infinity();
    bin.max = -std::numeric_limits<double>::infinity();
    bins.push_back(bin);
  }
  std::vector<std::vector<double>> rts(bins.size());
  for (const TracerResidence& t : tracers) {
    auto it = std::upper_bound(edges.begin(), edges.end(), t.x0);
    if (it == edges.begin()) continue;
    size_t b = static_cast<size_t>(it - edges.begin()) - 1;
    if (b >= bins.size()) {
      if (t.x0 == edges.back() && !bins.empty()) b = bins.size() - 1; else continue;
    }
    RtBin& bin = bins[b];
    if (!std::isfinite(t.rt)) {
      ++bin.censored;
      continue;
    }
    ++bin.count;
    rts[b].push_back(t.rt);
    bin.min = std::min(bin.min, t.rt);
    bin.max = std::max(bin.max, t.rt);
  }
  constexpr int kResamples = 2000;
  std::mt19937_64 rng(20240611);  // fixed: the interval is reproducible
  std::vector<double> means(kResamples);
  for (size_t b = 0; b < bins.size(); ++b) {
    RtBin& bin = bins[b];
    const std::vector<double>& v = rts[b];
    double sum = 0.0;
    for (double x : v) sum += x;
    bin.mean = v.empty() ? nan : sum / v.size();
    if (v.empty()) bin.min = bin.max = nan;
    const int64_t all = bin.count + bin.censored;
    bin.mean_censored_at_stop =
        bin.censored == 0 ? bin.mean : (all > 0 ? (sum + bin.censored * stop_rt) / all : nan);
    bin.ci_lo = bin.ci_hi = nan;
    if (v.size() >= 2) {
      std::uniform_int_distribution<size_t> pick(0, v.size() - 1);
      for (double& m : means) {
        double s = 0.0;
        for (size_t k = 0; k < v.size(); ++k) s += v[pick(rng)];
        m = s / v.size();
      }
      std::sort(means.begin(), means.end());
      bin.ci_lo = means[static_cast<size_t>(0.025 * (kResamples - 1))];
      bin.ci_hi = means[static_cast<size_t>(0.975 * (kResamples - 1))];
    }
  }
  return bins;
}

void FluxCounter::Crossings(const std::vector<double>& z_before, const std::vector<double>& z_after,
                            const std::vector<double>& volume) {
  for (size_t k = 0; k < z_.size(); ++k) {
    const double zp = z_[k];
    double v = 0.0;
    for (size_t i = 0; i < z_before.size(); ++i) {
      if (z_before[i] >= zp && z_after[i] < zp) v += volume[i];
      else if (z_before[i] < zp && z_after[i] >= zp) v -= volume[i];
    }
    volume_[k] += v;
  }
}

}  // namespace hxdem
