#include "hxdem/case/results_json.h"

#include <google/protobuf/util/json_util.h>

namespace hxdem::casefile {

std::string JobResultsToJson(const hxdem::v1::JobResults& r) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  std::string json;
  if (!google::protobuf::util::MessageToJsonString(r, &json, options).ok()) return "";
  if (json.empty() || json.back() != '\n') json += '\n';
  return json;
}

}  // namespace hxdem::casefile
