// The runner as the one translation layer between the engine and the wire:
// the engine's Phase, Progress and StudyResult as hxdem.v1 messages. The
// server (through EngineJobRunner) and hxdem-run both use these, so the
// service and the client see only protos and never an engine header.
#pragma once

#include <string>

#include "hxdem/study.h"
#include "hxdem/v1/service.pb.h"

namespace hxdem::server {

v1::Phase PhaseToProto(Phase phase);

// Every field of `progress`, K (time_scale) included.
v1::Progress ProgressToProto(const Progress& progress);

// The tabular results of a finished study. `case_hash` goes into the run
// statistics; the artifact is left for the caller (it knows the file).
v1::JobResults ResultsToProto(const StudyResult& result, const std::string& job_id,
                              const std::string& case_hash);

}  // namespace hxdem::server
