// Analyses computed while a study runs: coarse-grained velocity and solid
// fraction fields, region velocities, voidage in areas, residence times,
// solids flux through planes. Plain data in and out; no I/O.
//
// Weights: a particle contributes to an x-z area (a rectangle extended over
// the whole depth) with the volume of its sphere inside that prism, computed
// by SphereRectVolume. Velocities are mass-weighted with those volumes
// (v = sum m v phi / sum m phi, phi = volume inside / particle volume);
// solid fraction is the solid volume inside over the prism volume.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hxdem/particles.h"
#include "hxdem/study.h"

namespace hxdem {

// Volume [m^3] of the sphere (centre c, radius r) inside the prism
// x0 <= x <= x1, z0 <= z <= z1 (any y). The area of the disc slice between two
// vertical lines is analytic; over z it is integrated analytically where the
// slices lie wholly inside, elsewhere by Gauss-Legendre quadrature on pieces
// split where a slice circle touches an edge (relative error about 1e-9 or
// better; a sphere fully inside gives 4/3 pi r^3 exactly).
double SphereRectVolume(const Vec3& c, double r, const Rect& rect);

// Area [m^2] of the disc of radius r centred at (cx, cz) that lies inside
// `rect` (the cross-section of a tube inside an area). Exact up to rounding:
// the disc's chord is integrated in closed form (1/2 (u h + r^2 asin(u/r)),
// h = sqrt(r^2 - u^2)) on pieces split where the circle crosses z = z0 or
// z1. 0 where they meet only along an edge or at a point (an edge computed
// as cx + r may lie an ulp inside: a sliver of about 1e-25 m^2).
double DiscRectArea(double cx, double cz, double r, const Rect& rect);

// The height of the bed surface [m]: the bed [0, width] is cut into columns
// of equal width, as many as fit at least `column_width` wide; in each column
// the highest particle top (z + r, over the particles whose centre lies in the
// column) is its surface; the bed's surface is the lowest of those. A column
// without a particle makes it -infinity.
// Why this estimator: the exchanger is full only while the bed covers the
// inlet across the whole width, so a dip anywhere (a crater over a fast
// channel, a wall column lagging behind) must count; a high percentile of all
// particle tops would see the high parts and miss the dip. Within a column the
// highest top is robust in a dense slow bed (nothing flies): a sphere perched
// on the surface raises only its own column, by at most a diameter, and the
// minimum over the columns ignores it unless that column is the lowest. The
// study uses columns two largest diameters wide, so that each holds several
// surface spheres (a column's top is the bed's, not the gap between two).
double BedSurfaceHeight(const ParticleStore& p, double width, double column_width);

// Batch means: the standard error of the mean of `x` (samples in time
// order, correlated) from `batches` consecutive batches of nearly equal
// length (sample k goes to batch k * batches / n): SE = sd(batch means) /
// sqrt(batches), unbiased when a batch is much longer than the samples'
// correlation time (the batch means are then independent). NaN below 2
// batches or 2 samples. (Flegal & Jones, Ann. Statist. 38 (2010) 1034, for
// the method; the batch rule the study uses is ErrorBatches.)
double BatchMeansError(const std::vector<double>& x, int batches);
// The same for a ratio of sums, sum(num) / sum(den) (a mass-weighted mean
// velocity: num = sum m v, den = sum m per sample): each batch's ratio of its
// sums, their spread about the whole ratio. A batch with sum(den) == 0 is
// left out (an area a batch never saw filled); NaN below 2 batches left.
double RatioBatchMeansError(const std::vector<double>& num, const std::vector<double>& den, int batches);

// The study's batch rule for `samples` samples spread over `duration` [s]:
// floor(duration / correlation_time) batches, so that each is at least
// `correlation_time` long and the batch means are nearly independent, capped
// at kMaxErrorBatches (ten batch means give the error with 9 degrees of
// freedom, about 24 % relative scatter of the error itself; more and shorter
// batches would become correlated) and at `samples`. Below 2 the error is not
// reported (NaN). The study's correlation time is d / v_b, the time the bed
// takes to move one largest diameter at the baffle speed: by then the
// spheres in an area have mostly been replaced or rearranged, so a region's
// sample no longer remembers the one before.
inline constexpr int kMaxErrorBatches = 10;
int ErrorBatches(int64_t samples, double duration, double correlation_time);

// Time-averaged fields on a regular x-z grid.
class FieldAccumulator {
 public:
  FieldAccumulator(int nx, int nz, double x0, double z0, double dx, double dz, double depth);
  // Adds one sample. `velocity_scale` converts simulated to physical velocity (1/K).
  void Sample(const ParticleStore& p, double velocity_scale);
  // Averages; `slow_threshold` marks cells whose |vz| is below (1 - t) x the
  // bulk |vz| (the mass-weighted mean over cells with solid fraction > 0.3).
  FieldGrid Finish(double slow_threshold) const;
  int64_t samples() const { return samples_; }
  void set_threads(int n) { threads_ = n; }  // OpenMP threads for Sample (0: all)

  // The running sums, plain data (a checkpoint saves and restores them).
  struct Sums {
    std::vector<double> m, mvx, mvz, vol;
    int64_t samples = 0;
  };
  Sums sums() const { return {m_, mvx_, mvz_, vol_, samples_}; }
  // REQUIRES: `s` came from sums() of an accumulator on the same grid.
  void set_sums(Sums s) {
    m_ = std::move(s.m), mvx_ = std::move(s.mvx), mvz_ = std::move(s.mvz), vol_ = std::move(s.vol);
    samples_ = s.samples;
  }

 private:
  int threads_ = 0;
  int nx_, nz_;
  double x0_, z0_, dx_, dz_, depth_;
  std::vector<double> m_, mvx_, mvz_, vol_;
  int64_t samples_ = 0;
};

// Mass-weighted velocity and solid fraction over named areas, per sample, so
// that a time average and its standard error can be reported. The errors are
// batch means (BatchMeansError, RatioBatchMeansError) over `batches`
// consecutive batches of the samples; an area without samples (or never
// holding a particle, for velocities) reports NaN. The solid fraction is
// the solids over each area's part that can hold solids: inside the side
// walls, 0 <= x <= width, and outside the cross-section of every tube of
// `tubes` (DiscRectArea): past a wall or inside a tube no solids can be,
// and counting it would read as voids. REQUIRES: the rectangles of one area
// do not overlap (they would count the same spheres twice; the case library
// refuses such areas and the default ones are cut apart), nor do the tubes.
// The study passes its tubes for the regions and the voidage areas alike
// (a FAR holds its tube column's cross-section); the velocity, the
// mass-weighted mean, does not depend on the area.
class AreaAccumulator {
 public:
  AreaAccumulator(std::vector<NamedArea> areas, double depth, double width,
                  const std::vector<TubeSpec>& tubes = {});
  void Sample(const ParticleStore& p, double velocity_scale);
  // vx, vz: sum over samples of sum m v / sum of sum m; solid fraction: the
  // mean over samples; each with its batch-means standard error.
  std::vector<RegionVelocity> Velocities(int batches) const;
  // Voidage 1 - solid fraction: mean over samples and its batch-means error.
  std::vector<VoidageResult> Voidages(int batches) const;
  const std::vector<NamedArea>& areas() const { return areas_; }
  void set_threads(int n) { threads_ = n; }  // OpenMP threads for Sample (0: all)

  // The per-sample sums, plain data (a checkpoint saves and restores them):
  // per area, per sample, sum of m, m vx, m vz (physical) and the solid
  // fraction.
  struct Sums {
    std::vector<std::vector<double>> m, mvx, mvz, solid;
  };
  Sums sums() const { return {m_, mvx_, mvz_, solid_}; }
  // REQUIRES: `s` came from sums() of an accumulator over the same areas.
  void set_sums(Sums s) {
    m_ = std::move(s.m), mvx_ = std::move(s.mvx), mvz_ = std::move(s.mvz), solid_ = std::move(s.solid);
  }

 private:
  int threads_ = 0;
  std::vector<NamedArea> areas_;
  std::vector<double> area_m2_;
  double depth_;
  std::vector<std::vector<double>> m_, mvx_, mvz_, solid_;  // per area, per sample
};

// RT profile: bins by initial x, statistics of RT = t / mean t over tracers
// that left, a 95 % bootstrap interval of each bin's mean (2,000 resamples
// of the bin's tracers, percentile interval, fixed seed: deterministic; the
// normalising mean held fixed), and the tracers that did not leave (time
// NaN): counted per bin, and included at `stop_rt` (the stop time / mean t)
// in mean_censored_at_stop. REQUIRES: edges sorted, labels empty or
// edges.size() - 1 long.
std::vector<RtBin> RtProfile(const std::vector<TracerResidence>& tracers, const std::vector<double>& edges,
                             const std::vector<std::string>& labels,
                             double stop_rt = std::numeric_limits<double>::quiet_NaN());

// Counts solid volume crossing horizontal planes (downward positive).
class FluxCounter {
 public:
  explicit FluxCounter(std::vector<double> planes_z) : z_(std::move(planes_z)), volume_(z_.size(), 0.0) {}
  // Compares each particle's z with its z at the previous call (by index:
  // REQUIRES the particle order to be the same as at the previous call, so
  // call Reset after a re-sort; the study keys by id instead).
  void Crossings(const std::vector<double>& z_before, const std::vector<double>& z_after,
                 const std::vector<double>& volume);
  const std::vector<double>& planes() const { return z_; }
  const std::vector<double>& volume() const { return volume_; }
  // REQUIRES: one volume per plane (a checkpoint restores volume()).
  void set_volume(std::vector<double> v) { volume_ = std::move(v); }
  void Reset() { volume_.assign(z_.size(), 0.0); }  // zero the counts, keep the planes

 private:
  std::vector<double> z_;
  std::vector<double> volume_;
};

}  // namespace hxdem
