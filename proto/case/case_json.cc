// JSON reading and writing of cases, and the text form of violations.
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>

#include <google/protobuf/util/json_util.h>

#include "proto/case/case_unknown_fields_internal.h"
#include "hxdem/case/case_file.h"

namespace hxdem::casefile {
namespace {

// protobuf 3.21's JSON parser reports one problem as free text, e.g.
//   "INVALID_ARGUMENT:(exchanger) widht: Cannot find field."      unknown field
//   "INVALID_ARGUMENT:bogus: Cannot find field."                  same, top level
//   "INVALID_ARGUMENT:(exchanger.width): invalid value \"wide\" for type TYPE_DOUBLE"
//   "INVALID_ARGUMENT:exchanger: Proto field is not repeating, cannot start list."
//   "INVALID_ARGUMENT:Unexpected token.\n}}\n^"                    syntax error
// Paths in parentheses use proto names (time_scale); we convert them to the
// JSON names a case file uses (timeScale). The format is not a stable API:
// text that matches no pattern is still reported whole, under field "".
// Unknown fields are found by FindUnknownFields instead wherever the document
// is valid JSON; the text is the fallback for one that is not.

constexpr const char* kUnknownFieldText = "Cannot find field";

// "materials.particle_wall" -> "materials.particleWall".
std::string ToJsonPath(const std::string& proto_path) {
  std::string out;
  bool upper_next = false;
  for (char ch : proto_path) {
    if (ch == '_') {
      upper_next = true;
    } else {
      out += upper_next ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
      upper_next = false;
    }
  }
  return out;
}

std::string Join(const std::string& parent, const std::string& name) {
  if (parent.empty()) return name;
  return name.empty() ? parent : parent + "." + name;
}

bool IsPathText(const std::string& s) {
  if (s.empty()) return false;
  for (char ch : s) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.' && ch != '[' && ch != ']') {
      return false;
    }
  }
  return true;
}

Violation JsonErrorToViolation(const std::string& raw) {
  std::string text = raw;
  const std::string kPrefix = "INVALID_ARGUMENT:";
  if (text.rfind(kPrefix, 0) == 0) text = text.substr(kPrefix.size());

  // Split off "(path)" and then "name:" where present.
  std::string parent;
  std::string rest = text;
  if (!rest.empty() && rest.front() == '(') {
    if (const auto close = rest.find(')'); close != std::string::npos) {
      parent = ToJsonPath(rest.substr(1, close - 1));
      rest = rest.substr(close + 1);
    }
  }
  while (!rest.empty() && (rest.front() == ':' || rest.front() == ' ')) rest.erase(0, 1);
  std::string name;
  if (const auto colon = rest.find(": "); colon != std::string::npos && IsPathText(rest.substr(0, colon))) {
    name = rest.substr(0, colon);
    rest = rest.substr(colon + 2);
  }

  Violation v;
  if (rest.find(kUnknownFieldText) != std::string::npos) {
    v.field = Join(parent, name);
    // The name is lost when it is not identifier text (e.g. "wid-ht"): then
    // at least say where.
    v.description = (name.empty() ? "an unknown field in " + (parent.empty() ? std::string("the case") : parent)
                                  : "unknown field \"" + v.field + "\"") +
                    ": check its spelling and nesting against proto/hxdem/v1/case.proto "
                    "(names are lowerCamelCase, e.g. fillHeight) or remove it";
  } else if (!parent.empty() || !name.empty()) {
    v.field = Join(parent, ToJsonPath(name));
    v.description = rest + ": give a value of the field's type (numbers unquoted, e.g. 0.12; "
                           "enums by name, e.g. \"ROLLING_MODEL_EPSD\"; see proto/hxdem/v1/case.proto)";
  } else {
    v.description = "the case is not valid JSON for hxdem.v1.Case: " + text +
                    " (fix the syntax at the marked position: quotes, commas, braces)";
  }
  return v;
}

}  // namespace

CaseOrViolations ParseCaseJson(const std::string& json) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;  // a misspelt field must not silently default
  hxdem::v1::Case c;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &c, options);
  if (status.ok()) return c;
  // protobuf reports only its first problem. Every unknown field is listed
  // with its path; protobuf's own report is kept unless it is one of them.
  const std::string raw = status.ToString();
  std::vector<Violation> unknown = FindUnknownFields(json, *hxdem::v1::Case::descriptor());
  std::vector<Violation> errors;
  if (unknown.empty() || raw.find(kUnknownFieldText) == std::string::npos) {
    errors.push_back(JsonErrorToViolation(raw));
  }
  errors.insert(errors.end(), unknown.begin(), unknown.end());
  return errors;
}

CaseOrViolations LoadCaseFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return std::vector<Violation>{
        {"", "cannot read case file \"" + path + "\": check that the path exists and is readable"}};
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return std::vector<Violation>{{"", "error while reading case file \"" + path + "\""}};
  CaseOrViolations parsed = ParseCaseJson(buffer.str());
  if (parsed.ok()) return parsed;
  std::vector<Violation> errors = parsed.error();
  for (Violation& v : errors) {
    if (v.field.empty()) v.description = path + ": " + v.description;
  }
  return errors;
}

std::string FormatViolations(const std::vector<Violation>& violations) {
  std::string text;
  for (const auto& v : violations) {
    if (!text.empty()) text += '\n';
    text += v.field.empty() ? v.description : v.field + ": " + v.description;
  }
  return text;
}

std::string InvalidCaseMessage(const std::string& path, const std::vector<Violation>& violations) {
  const size_t n = violations.size();
  return path + " is not a valid case (" + std::to_string(n) + (n == 1 ? " problem" : " problems") + "):\n" +
         FormatViolations(violations);
}

std::string CaseToJson(const hxdem::v1::Case& c) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = false;  // lowerCamelCase, as case files are written
  std::string json;
  // Printing a valid message cannot fail (no Any fields to resolve); keep the
  // contract simple by returning what was printed.
  (void)google::protobuf::util::MessageToJsonString(c, &json, options);
  return json;
}

}  // namespace hxdem::casefile
