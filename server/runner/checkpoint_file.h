// Checkpoint files: a StudyCheckpoint (hxdem/study_checkpoint.h) on disk,
// written atomically (temporary file, fsync, rename: atomic_file.h) and
// checked when read back.
//
// Why a versioned binary file and not HDF5: a checkpoint is read only by the
// same hxdem build that wrote it, to resume, so it needs no schema a tool can
// browse; it needs every double exactly (raw bytes, NaN included), nested
// vectors of structs (patterns, trajectories, area samples) without a
// dataset per field, and a checksum over all of it. HDF5 would add a library
// lock (result writes are serialised) and a file that a crash mid-write can
// leave unreadable; here a torn or damaged file is simply detected.
//
// Layout (little-endian, the host's, as the file never leaves the machine):
//   8 bytes   magic "HXDEMCK\n"
//   u32       format version (kCheckpointFormatVersion)
//   u32       0x01020304 (byte order)
//   u64       payload size [bytes]
//   32 bytes  SHA-256 of the payload
//   payload   case hash, engine version, then every field of the checkpoint
//
// The payload is produced and consumed by one function per struct that
// names all of its fields with a structured binding, for writing and
// reading alike: a field added to any struct of the checkpoint (the
// recorder's state, say) stops the build until it is serialised too.
#pragma once

#include <cstdint>
#include <string>

#include "hxdem/common/status.h"
#include "hxdem/study_checkpoint.h"

namespace hxdem::server {

// 2: the recorder keeps the bed surface per sample and when it fell below the
// inlet + margin (the averaging window's end).
// 3: the area accumulators keep m, m vx, m vz per sample (for their errors).
// 4: StudyCheckpoint::fill_time (a poured fill's end).
// 5: the recorder keeps the solid fraction of the solids discharged during
// the window (the baffle flux), not the layer above the baffle per sample.
inline constexpr uint32_t kCheckpointFormatVersion = 5;

// The checkpoint as bytes, stamped with `case_hash` and EngineVersion().
std::string EncodeCheckpoint(const StudyCheckpoint& s, const std::string& case_hash);

// The checkpoint in `bytes`. kInvalidArgument, with the reason in words, for
// anything but an intact checkpoint of this format version, of this engine
// build and of the case `case_hash`: too short or truncated, wrong magic,
// another version or byte order, a checksum mismatch, another case or
// engine, or a payload that does not decode exactly.
Result<StudyCheckpoint> DecodeCheckpoint(const std::string& bytes, const std::string& case_hash);

// EncodeCheckpoint to `path`, atomically; its size in bytes.
Result<int64_t> WriteCheckpointFile(const std::string& path, const StudyCheckpoint& s,
                                    const std::string& case_hash);
// DecodeCheckpoint of the file at `path`; kNotFound if there is none,
// kInternal if it cannot be read (message names the path).
Result<StudyCheckpoint> ReadCheckpointFile(const std::string& path, const std::string& case_hash);

// A finished replica's results (a job of several replicas keeps each beside
// its checkpoint, so a resumed job runs only the replicas not yet done): the
// same file format with a StudyResult as the payload, every double exact.
// `stamp` names the case and the replica (run_job.cc), and decoding checks
// it as DecodeCheckpoint checks the case hash; the errors are the same.
std::string EncodeReplicaResult(const StudyResult& r, const std::string& stamp);
Result<StudyResult> DecodeReplicaResult(const std::string& bytes, const std::string& stamp);
Result<int64_t> WriteReplicaResultFile(const std::string& path, const StudyResult& r, const std::string& stamp);
Result<StudyResult> ReadReplicaResultFile(const std::string& path, const std::string& stamp);

}  // namespace hxdem::server
