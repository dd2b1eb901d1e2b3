#include "server/service/job_proto.h"

#include <google/protobuf/util/json_util.h>

namespace hxdem::server {

v1::JobState StateToProto(JobState state) {
  switch (state) {
    case JobState::kQueued: return v1::JOB_STATE_QUEUED;
    case JobState::kRunning: return v1::JOB_STATE_RUNNING;
    case JobState::kSucceeded: return v1::JOB_STATE_SUCCEEDED;
    case JobState::kFailed: return v1::JOB_STATE_FAILED;
    case JobState::kCancelled: return v1::JOB_STATE_CANCELLED;
  }
  return v1::JOB_STATE_UNSPECIFIED;
}

std::optional<JobState> StateFromProto(v1::JobState state) {
  switch (state) {
    case v1::JOB_STATE_QUEUED: return JobState::kQueued;
    case v1::JOB_STATE_RUNNING: return JobState::kRunning;
    case v1::JOB_STATE_SUCCEEDED: return JobState::kSucceeded;
    case v1::JOB_STATE_FAILED: return JobState::kFailed;
    case v1::JOB_STATE_CANCELLED: return JobState::kCancelled;
    default: return std::nullopt;
  }
}

v1::Job JobToProto(const JobRecord& r, bool with_case) {
  v1::Job job;
  job.set_id(r.id);
  job.set_state(StateToProto(r.state));
  job.set_error(r.error);
  job.mutable_labels()->insert(r.labels.begin(), r.labels.end());
  job.set_priority(r.priority);
  job.set_request_id(r.request_id);
  job.set_case_hash(r.case_hash);
  job.set_created_unix_ms(r.created_ms);
  job.set_started_unix_ms(r.started_ms);
  job.set_finished_unix_ms(r.finished_ms);
  job.set_cancel_requested(r.cancel_requested);
  job.set_attempts(r.attempts);
  job.set_owner(r.owner);
  job.set_heartbeat_unix_ms(r.heartbeat_ms);
  job.set_interruptions(r.interruptions);
  if (!r.progress_json.empty()) {
    v1::Progress progress;
    if (MessageFromStoreJson(r.progress_json, &progress)) *job.mutable_progress() = progress;
  }
  if (with_case && !r.case_json.empty()) {
    v1::Case c;
    if (MessageFromStoreJson(r.case_json, &c)) *job.mutable_case_() = c;
  }
  return job;
}

std::string MessageToStoreJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string json;
  // Printing a well-formed message cannot fail (no Any with unknown types here).
  (void)google::protobuf::util::MessageToJsonString(message, &json, options);
  return json;
}

bool MessageFromStoreJson(const std::string& json, google::protobuf::Message* out) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = true;  // a newer server may have added fields
  return google::protobuf::util::JsonStringToMessage(json, out, options).ok();
}

}  // namespace hxdem::server
