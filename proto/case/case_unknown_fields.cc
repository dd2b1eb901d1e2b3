#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <utility>
#include <vector>

#include "proto/case/case_unknown_fields_internal.h"

namespace hxdem::casefile {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Value;

std::string Join(const std::string& parent, const std::string& name) {
  return parent.empty() ? name : parent + "." + name;
}

// The JSON name of `d`'s field closest in spelling to `key`, or "" when none
// is close: within a third of the longer name's length (at least 1, at most
// 3 edits), so "widht" suggests "width" but "bogus" suggests nothing.
std::string ClosestFieldName(const std::string& key, const Descriptor& d) {
  std::string best;
  size_t best_distance = 0;
  for (int i = 0; i < d.field_count(); ++i) {
    const std::string& name = d.field(i)->json_name();
    const size_t distance = SpellingDistance(key, name);
    const size_t limit = std::clamp<size_t>(std::max(key.size(), name.size()) / 3, 1, 3);
    if (distance <= limit && (best.empty() || distance < best_distance)) {
      best = name;
      best_distance = distance;
    }
  }
  return best;
}

Violation UnknownField(const std::string& parent, const std::string& key, const Descriptor& d) {
  Violation v;
  v.field = Join(parent, key);
  v.description = "unknown field \"" + v.field + "\"";
  if (const std::string suggestion = ClosestFieldName(key, d); !suggestion.empty()) {
    v.description += ": did you mean \"" + Join(parent, suggestion) + "\"?";
  } else {
    v.description += ": " + (parent.empty() ? std::string("a case") : parent) + " has no field of that name.";
  }
  v.description +=
      " Check its spelling and nesting against proto/hxdem/v1/case.proto (names are lowerCamelCase, "
      "e.g. fillHeight) or remove it";
  return v;
}

// The field `key` names: protobuf's JSON parser accepts the JSON name and the
// proto name alike. (protobuf 3.21's Descriptor has no FindFieldByJsonName.)
const FieldDescriptor* FindField(const Descriptor& d, const std::string& key) {
  for (int i = 0; i < d.field_count(); ++i) {
    const FieldDescriptor* f = d.field(i);
    if (f->json_name() == key || f->name() == key) return f;
  }
  return nullptr;
}

// REQUIRES: `value` sits where a message of type `d` is expected. Values of
// the wrong JSON type are left alone: protobuf's parser reports those.
void Walk(const Value& value, const Descriptor& d, const std::string& path, std::vector<Violation>* out) {
  if (value.kind_case() != Value::kStructValue) return;
  // Struct keeps no key order; sort so the report is the same on every run.
  std::vector<std::string> keys;
  for (const auto& entry : value.struct_value().fields()) keys.push_back(entry.first);
  std::sort(keys.begin(), keys.end());
  for (const std::string& key : keys) {
    const Value& child = value.struct_value().fields().at(key);
    const FieldDescriptor* f = FindField(d, key);
    if (f == nullptr) {
      out->push_back(UnknownField(path, key, d));
      continue;
    }
    if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE || f->is_map()) continue;
    const Descriptor& type = *f->message_type();
    // Well-known types have their own JSON forms; a case holds none today.
    if (type.file()->package() == "google.protobuf") continue;
    const std::string field_path = Join(path, f->json_name());
    if (!f->is_repeated()) {
      Walk(child, type, field_path, out);
    } else if (child.kind_case() == Value::kListValue) {
      const auto& items = child.list_value().values();
      for (int i = 0; i < items.size(); ++i) {
        Walk(items[i], type, field_path + "[" + std::to_string(i) + "]", out);
      }
    }
  }
}

}  // namespace

size_t SpellingDistance(std::string_view a, std::string_view b) {
  auto lower = [](char ch) { return static_cast<char>(std::tolower(static_cast<unsigned char>(ch))); };
  // Three rolling rows of the dynamic programme: i-2, i-1, i.
  std::vector<size_t> before(b.size() + 1), previous(b.size() + 1), current(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) previous[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, previous[j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[b.size()];
}

std::vector<Violation> FindUnknownFields(const std::string& json, const Descriptor& root) {
  Value document;
  if (!google::protobuf::util::JsonStringToMessage(json, &document).ok()) return {};
  std::vector<Violation> out;
  Walk(document, root, "", &out);
  return out;
}

}  // namespace hxdem::casefile
