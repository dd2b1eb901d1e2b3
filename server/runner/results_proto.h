// The runner as the one translation layer between the engine and the wire:
// the engine's Phase, Progress and StudyResult as hxdem.v1 messages. The
// server (through EngineJobRunner) and hxdem-run both use these, so the
// service and the client see only protos and never an engine header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hxdem/study.h"
#include "hxdem/v1/service.pb.h"
#include "server/runner/replica_pool.h"

namespace hxdem::server {

v1::Phase PhaseToProto(Phase phase);

// Every field of `progress`, K (time_scale) included.
v1::Progress ProgressToProto(const Progress& progress);

// The tabular results of a finished study (replica_count 1). `case_hash`
// and `seed` (the fill's) go into the run statistics; the artifact is left
// for the caller (it knows the file).
v1::JobResults ResultsToProto(const StudyResult& result, const std::string& job_id,
                              const std::string& case_hash, uint64_t seed);

// The results of a job of replicas.size() > 1 replicas with seeds
// first_seed, first_seed + 1, ...: the pooled tables of `pooled`
// (PoolReplicas(replicas)), each replica's ResultsToProto (without a job id)
// in `replicas`, and replica_count.
v1::JobResults PooledResultsToProto(const std::vector<StudyResult>& replicas, const PooledResults& pooled,
                                    const std::string& job_id, const std::string& case_hash,
                                    uint64_t first_seed);

}  // namespace hxdem::server
