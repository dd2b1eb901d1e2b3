#include "server/runner/checkpoint_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include "server/runner/atomic_file.h"
#include "hxdem/common/sha256.h"

namespace hxdem::server {
namespace {

constexpr char kMagic[8] = {'H', 'X', 'D', 'E', 'M', 'C', 'K', '\n'};
constexpr uint32_t kByteOrder = 0x01020304;
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 32;

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is stored as three packed doubles");

// The two archives. Io(archive, value) below is written once for both: the
// writer appends the value's bytes, the reader fills the value in and stops
// at the first byte that is missing (ok = false).
struct Writer {
  static constexpr bool kReading = false;
  std::string out;
  template <class T>
  void Raw(T* p, size_t n) {
    out.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  }
  bool Fits(uint64_t, size_t) const { return true; }
};

struct Reader {
  static constexpr bool kReading = true;
  const char* p = nullptr;
  const char* end = nullptr;
  bool ok = true;
  template <class T>
  void Raw(T* dst, size_t n) {
    const size_t bytes = n * sizeof(T);
    if (!ok || static_cast<size_t>(end - p) < bytes) {
      ok = false;
      return;
    }
    if (bytes > 0) std::memcpy(static_cast<void*>(dst), p, bytes);
    p += bytes;
  }
  // Whether `n` elements of at least `min_bytes` each can still follow: a
  // damaged count must not make the reader allocate without bound.
  bool Fits(uint64_t n, size_t min_bytes) {
    ok = ok && n <= static_cast<uint64_t>(end - p) / min_bytes;
    return ok;
  }
};

template <class T>
constexpr bool kPacked = std::is_arithmetic_v<T> || std::is_same_v<T, Vec3>;

// Every overload is declared before any is defined, so that each finds the
// others whatever the order (the types live in namespace hxdem, where
// argument-dependent lookup would not look for these).
template <class A, class T>
  requires(std::is_arithmetic_v<T> || std::is_enum_v<T>)
void Io(A& a, T& v);
template <class A>
void Io(A& a, Vec3& v);
template <class A>
void Io(A& a, std::string& v);
template <class A, class T>
void Io(A& a, std::vector<T>& v);
template <class A, class T, class U>
void Io(A& a, std::pair<T, U>& v);
template <class A>
void Io(A& a, ParticleStore& v);
template <class A>
void Io(A& a, ContactHistory& v);
template <class A>
void Io(A& a, SimulationState& v);
template <class A>
void Io(A& a, Wall& v);
template <class A>
void Io(A& a, TracerLayer& v);
template <class A>
void Io(A& a, PatternSnapshot& v);
template <class A>
void Io(A& a, Trajectory& v);
template <class A>
void Io(A& a, FluxSeries& v);
template <class A>
void Io(A& a, FieldAccumulator::Sums& v);
template <class A>
void Io(A& a, AreaAccumulator::Sums& v);
template <class A>
void Io(A& a, DischargeRecorder::State& v);
template <class A>
void Io(A& a, StudyCheckpoint& v);
template <class A>
void Io(A& a, StudyResult& v);

template <class A, class... T>
void Fields(A& a, T&... fields) {
  (Io(a, fields), ...);
}

template <class A, class T>
  requires(std::is_arithmetic_v<T> || std::is_enum_v<T>)
void Io(A& a, T& v) {
  a.Raw(&v, 1);
}

template <class A>
void Io(A& a, Vec3& v) {
  a.Raw(v.data(), 3);
}

template <class A>
void Io(A& a, std::string& v) {
  uint64_t n = v.size();
  Io(a, n);
  if constexpr (A::kReading) {
    if (!a.Fits(n, 1)) return;
    v.resize(n);
  }
  a.Raw(v.data(), v.size());
}

template <class A, class T>
void Io(A& a, std::vector<T>& v) {
  uint64_t n = v.size();
  Io(a, n);
  if constexpr (A::kReading) {
    if (!a.Fits(n, kPacked<T> ? sizeof(T) : 1)) return;
    v.resize(n);
  }
  if constexpr (std::is_same_v<T, Vec3>) {
    a.Raw(reinterpret_cast<double*>(v.data()), 3 * v.size());
  } else if constexpr (std::is_arithmetic_v<T>) {
    a.Raw(v.data(), v.size());
  } else {
    for (T& e : v) Io(a, e);
  }
}

template <class A, class T, class U>
void Io(A& a, std::pair<T, U>& v) {
  Fields(a, v.first, v.second);
}

// One function per struct: the structured binding names every field, so a
// field added to the struct is a compile error here until it is listed.
template <class A>
void Io(A& a, ParticleStore& v) {
  auto& [x, vel, w, f, t, radius, inv_mass, inv_inertia, id, material, tags] = v;
  Fields(a, x, vel, w, f, t, radius, inv_mass, inv_inertia, id, material, tags);
}

template <class A>
void Io(A& a, ContactHistory& v) {
  auto& [pa, pb, tangential, rolling] = v;
  Fields(a, pa, pb, tangential, rolling);
}

template <class A>
void Io(A& a, SimulationState& v) {
  auto& [particles, x_at_build, contacts, wall_points, wall_points_at_build, wall_velocities, time, step,
         builds, rng_state] = v;
  Fields(a, particles, x_at_build, contacts, wall_points, wall_points_at_build, wall_velocities, time, step,
         builds, rng_state);
}

template <class A>
void Io(A& a, Wall& v) {
  auto& [kind, name, material, point, normal, lo, hi, velocity, center, radius] = v;
  Fields(a, kind, name, material, point, normal, lo, hi, velocity, center, radius);
}

template <class A>
void Io(A& a, TracerLayer& v) {
  auto& [ids, x0, tracked] = v;
  Fields(a, ids, x0, tracked);
}

template <class A>
void Io(A& a, PatternSnapshot& v) {
  auto& [physical_time, ids, positions, bed_positions, bed_velocities] = v;
  Fields(a, physical_time, ids, positions, bed_positions, bed_velocities);
}

template <class A>
void Io(A& a, Trajectory& v) {
  auto& [id, physical_time, positions] = v;
  Fields(a, id, physical_time, positions);
}

template <class A>
void Io(A& a, FluxSeries& v) {
  auto& [time, measured, expected] = v;
  Fields(a, time, measured, expected);
}

template <class A>
void Io(A& a, FieldAccumulator::Sums& v) {
  auto& [m, mvx, mvz, vol, samples] = v;
  Fields(a, m, mvx, mvz, vol, samples);
}

template <class A>
void Io(A& a, AreaAccumulator::Sums& v) {
  auto& [m, mvx, mvz, solid] = v;
  Fields(a, m, mvx, mvz, solid);
}

template <class A>
void Io(A& a, DischargeRecorder::State& v) {
  auto& [exit_time, tracers_out, z_prev, t_prev, physical, next_sample, flux_time, next_pattern,
         discharged_solid_fraction, patterns, trajectories, field, regions, voidages, flux_volume, flux_series, t_window,
         window_volume, surface_time, surface_z, emptied_at] = v;
  Fields(a, exit_time, tracers_out, z_prev, t_prev, physical, next_sample, flux_time, next_pattern,
         discharged_solid_fraction, patterns, trajectories, field, regions, voidages, flux_volume, flux_series, t_window,
         window_volume, surface_time, surface_z, emptied_at);
}

template <class A>
void Io(A& a, StudyCheckpoint& v) {
  auto& [phase, sim, walls, settle_time, fill_time, settle_steps, settle_interval_steps, discharge_t0, tracers,
         recorder, fraction, end_samples, wall_seconds] = v;
  Fields(a, phase, sim, walls, settle_time, fill_time, settle_steps, settle_interval_steps, discharge_t0, tracers,
         recorder, fraction, end_samples, wall_seconds);
}

// A finished replica's results (WriteReplicaResultFile).
template <class A>
void Io(A& a, RunStatistics& v) {
  auto& [particles, steps, settle_steps, discharge_steps, dt, rayleigh_time, time_scale, settle_time,
         discharge_physical_time, wall_seconds, particle_steps_per_second, threads, engine_version] = v;
  Fields(a, particles, steps, settle_steps, discharge_steps, dt, rayleigh_time, time_scale, settle_time,
         discharge_physical_time, wall_seconds, particle_steps_per_second, threads, engine_version);
}

template <class A>
void Io(A& a, TracerResidence& v) {
  auto& [id, x0, time, rt] = v;
  Fields(a, id, x0, time, rt);
}

template <class A>
void Io(A& a, RtBin& v) {
  auto& [label, x0, x1, count, mean, min, max, ci_lo, ci_hi, censored, mean_censored_at_stop] = v;
  Fields(a, label, x0, x1, count, mean, min, max, ci_lo, ci_hi, censored, mean_censored_at_stop);
}

template <class A>
void Io(A& a, FieldGrid& v) {
  auto& [nx, nz, x0, z0, dx, dz, vx, vz, solid_fraction, slow_cell, samples] = v;
  Fields(a, nx, nz, x0, z0, dx, dz, vx, vz, solid_fraction, slow_cell, samples);
}

template <class A>
void Io(A& a, RegionVelocity& v) {
  auto& [name, vx, vz, area, solid_fraction, vx_std_error, vz_std_error, solid_fraction_std_error, samples] = v;
  Fields(a, name, vx, vz, area, solid_fraction, vx_std_error, vz_std_error, solid_fraction_std_error, samples);
}

template <class A>
void Io(A& a, VoidageResult& v) {
  auto& [name, voidage, std_error, samples] = v;
  Fields(a, name, voidage, std_error, samples);
}

template <class A>
void Io(A& a, AveragingWindow& v) {
  auto& [requested_start, requested_end, start, end, shortened, inlet_z, margin, surface_below_at, surface_at_end,
         samples, error_batches, correlation_time, note, surface_time, surface_z] = v;
  Fields(a, requested_start, requested_end, start, end, shortened, inlet_z, margin, surface_below_at,
         surface_at_end, samples, error_batches, correlation_time, note, surface_time, surface_z);
}

template <class A>
void Io(A& a, FluxCheck& v) {
  auto& [z, measured, expected, relative_error] = v;
  Fields(a, z, measured, expected, relative_error);
}

template <class A>
void Io(A& a, FinalParticles& v) {
  auto& [id, position, velocity, radius, tags] = v;
  Fields(a, id, position, velocity, radius, tags);
}

template <class A>
void Io(A& a, StudyResult& v) {
  auto& [stats, tracers_total, tracers_out, mean_residence_time, tracers, rt_profile, field, regions, voidages,
         window, flux, flux_series, patterns, trajectories, final_state] = v;
  Fields(a, stats, tracers_total, tracers_out, mean_residence_time, tracers, rt_profile, field, regions, voidages,
         window, flux, flux_series, patterns, trajectories, final_state);
}

template <class T>
void PutScalar(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
T GetScalar(const std::string& in, size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  return v;
}

// The file of any payload: header, checksum, stamp, engine version, value.
template <class T>
std::string Encode(const T& value, const std::string& stamp) {
  Writer w;
  std::string hash = stamp, engine = EngineVersion();
  Fields(w, hash, engine);
  // The writer only reads the value.
  Io(w, const_cast<T&>(value));
  common::Sha256 sha;
  sha.Update(w.out);
  const common::Sha256::Digest digest = sha.Final();
  std::string out(kMagic, sizeof kMagic);
  PutScalar(out, kCheckpointFormatVersion);
  PutScalar(out, kByteOrder);
  PutScalar(out, static_cast<uint64_t>(w.out.size()));
  out.append(reinterpret_cast<const char*>(digest.data()), digest.size());
  out += w.out;
  return out;
}

template <class T>
Result<T> Decode(const std::string& bytes, const std::string& stamp) {
  if (bytes.size() < kHeaderBytes) {
    return Status::InvalidArgument("the checkpoint is truncated: " + std::to_string(bytes.size()) +
                                   " bytes, less than its " + std::to_string(kHeaderBytes) + "-byte header");
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    return Status::InvalidArgument("not an hxdem checkpoint (its first bytes are not \"HXDEMCK\")");
  }
  const uint32_t version = GetScalar<uint32_t>(bytes, 8);
  if (version != kCheckpointFormatVersion) {
    return Status::InvalidArgument("the checkpoint has format version " + std::to_string(version) +
                                   "; this hxdem reads version " + std::to_string(kCheckpointFormatVersion));
  }
  if (GetScalar<uint32_t>(bytes, 12) != kByteOrder) {
    return Status::InvalidArgument("the checkpoint was written on a machine of another byte order");
  }
  const uint64_t size = GetScalar<uint64_t>(bytes, 16);
  if (size != bytes.size() - kHeaderBytes) {
    return Status::InvalidArgument("the checkpoint is truncated or padded: its header promises " +
                                   std::to_string(size) + " bytes of state, the file holds " +
                                   std::to_string(bytes.size() - kHeaderBytes));
  }
  common::Sha256 sha;
  sha.Update(bytes.data() + kHeaderBytes, size);
  const common::Sha256::Digest digest = sha.Final();
  if (std::memcmp(digest.data(), bytes.data() + 24, digest.size()) != 0) {
    return Status::InvalidArgument("the checkpoint is damaged: its SHA-256 does not match its contents");
  }
  Reader r;
  r.p = bytes.data() + kHeaderBytes;
  r.end = bytes.data() + bytes.size();
  std::string hash, engine;
  Fields(r, hash, engine);
  if (!r.ok) return Status::InvalidArgument("the checkpoint's header fields do not decode");
  if (hash != stamp) {
    return Status::InvalidArgument("the checkpoint is of another case or replica (" + hash.substr(0, 32) +
                                   ", this one " + stamp.substr(0, 32) + ")");
  }
  if (engine != EngineVersion()) {
    return Status::InvalidArgument("the checkpoint was written by engine " + engine + ", this is engine " +
                                   EngineVersion() + ": its state might not continue bitwise");
  }
  T value;
  Io(r, value);
  if (!r.ok || r.p != r.end) {
    return Status::InvalidArgument("the checkpoint's state does not decode (" +
                                   std::string(r.ok ? "bytes left over" : "it ends early") + ")");
  }
  return value;
}

Result<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return Status::NotFound("no checkpoint at " + path);
    return Status::Internal("cannot open the checkpoint " + path + ": " + std::strerror(errno));
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status::Internal("cannot read the checkpoint " + path);
  return buffer.str();
}

// The file layer shared by checkpoints and finished replicas' results: the
// encoded bytes written atomically, and read back with the path in any error.
Result<int64_t> WriteBytes(const std::string& path, const std::string& bytes) {
  if (Status st = WriteFileAtomically(path, bytes); !st.ok()) return st;
  return static_cast<int64_t>(bytes.size());
}

template <class T, class DecodeFn>
Result<T> ReadAndDecode(const std::string& path, DecodeFn decode) {
  Result<std::string> bytes = ReadWholeFile(path);
  if (!bytes.ok()) return bytes.status();
  Result<T> value = decode(bytes.value());
  if (!value.ok()) return Status::InvalidArgument(path + ": " + value.status().message());
  return value;
}

}  // namespace

std::string EncodeCheckpoint(const StudyCheckpoint& s, const std::string& case_hash) {
  return Encode(s, case_hash);
}

Result<StudyCheckpoint> DecodeCheckpoint(const std::string& bytes, const std::string& case_hash) {
  Result<StudyCheckpoint> decoded = Decode<StudyCheckpoint>(bytes, case_hash);
  if (!decoded.ok()) return decoded.status();
  const StudyCheckpoint& s = decoded.value();
  if (s.phase != Phase::kFilling && s.phase != Phase::kSettling && s.phase != Phase::kDischarging) {
    return Status::InvalidArgument("the checkpoint names phase " + std::to_string(static_cast<int>(s.phase)) +
                                   ", which is not one a run resumes in");
  }
  return decoded;
}

Result<int64_t> WriteCheckpointFile(const std::string& path, const StudyCheckpoint& s,
                                    const std::string& case_hash) {
  return WriteBytes(path, EncodeCheckpoint(s, case_hash));
}

Result<StudyCheckpoint> ReadCheckpointFile(const std::string& path, const std::string& case_hash) {
  return ReadAndDecode<StudyCheckpoint>(path, [&](const std::string& b) { return DecodeCheckpoint(b, case_hash); });
}

std::string EncodeReplicaResult(const StudyResult& r, const std::string& stamp) { return Encode(r, stamp); }

Result<StudyResult> DecodeReplicaResult(const std::string& bytes, const std::string& stamp) {
  return Decode<StudyResult>(bytes, stamp);
}

Result<int64_t> WriteReplicaResultFile(const std::string& path, const StudyResult& r, const std::string& stamp) {
  return WriteBytes(path, EncodeReplicaResult(r, stamp));
}

Result<StudyResult> ReadReplicaResultFile(const std::string& path, const std::string& stamp) {
  return ReadAndDecode<StudyResult>(path, [&](const std::string& b) { return DecodeReplicaResult(b, stamp); });
}

}  // namespace hxdem::server
