// Translations between the server's job records and the hxdem.v1 wire
// messages, and the JSON the server keeps in the job store. (The engine's
// Progress and StudyResult become protos in the runner: server/runner/
// results_proto.h.)
//
// What the store holds for a job (all protobuf JSON, so it stays readable in
// sqlite3 and round-trips doubles exactly, NaN included):
//   progress_json  a hxdem.v1.Progress
//   results_json   a hxdem.v1.JobResults (with ArtifactInfo filled in)
#pragma once

#include <optional>
#include <string>

#include <google/protobuf/message.h>

#include "hxdem/v1/service.pb.h"
#include "server/store/job_store.h"

namespace hxdem::server {

v1::JobState StateToProto(JobState state);
// std::nullopt for JOB_STATE_UNSPECIFIED (and unknown values).
std::optional<JobState> StateFromProto(v1::JobState state);

// The Job message for a stored record. `with_case`: also parse case_json into
// Job.case (GetJob / SubmitJob); the stored progress_json fills Job.progress.
// Stored JSON that fails to parse is left out (it was written by this server,
// so that is a bug, not a user error, and must not fail the call).
v1::Job JobToProto(const JobRecord& record, bool with_case);

// Protobuf JSON for the store (field names as in the proto, compact).
std::string MessageToStoreJson(const google::protobuf::Message& message);
// Parses store JSON; false (and `out` unspecified) if it does not parse.
bool MessageFromStoreJson(const std::string& json, google::protobuf::Message* out);

}  // namespace hxdem::server
