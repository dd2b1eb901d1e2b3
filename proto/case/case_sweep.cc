// Parameter sweeps over case fields (case_sweep.h), by protobuf reflection:
// a path is resolved against the Case descriptor, so every field of
// case.proto can be swept without a list kept by hand.
#include "hxdem/case/case_sweep.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <set>
#include <system_error>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

namespace hxdem::casefile {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::EnumValueDescriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

// One step of a path: a field name and, for a list, an element index.
struct Segment {
  std::string name;
  int index = -1;  // -1: no [i]
};

// "tubes[1].x" -> {tubes,1}, {x}; "" on success, else what is malformed.
std::string SplitPath(const std::string& path, std::vector<Segment>* out) {
  if (path.empty()) return "the field path is empty; name a case field such as timeScale or tubeGrid.diameter";
  size_t start = 0;
  while (start <= path.size()) {
    const size_t dot = path.find('.', start);
    std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    Segment seg;
    if (const size_t open = part.find('['); open != std::string::npos) {
      const size_t close = part.find(']', open);
      const std::string digits = part.substr(open + 1, close == std::string::npos ? 0 : close - open - 1);
      int index = -1;
      const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
      if (close != part.size() - 1 || digits.empty() || ec != std::errc() ||
          ptr != digits.data() + digits.size() || index < 0) {
        return "'" + part + "' in '" + path + "' is not NAME or NAME[INDEX] with INDEX a number from 0";
      }
      seg.index = index;
      part.resize(open);
    }
    if (part.empty()) return "'" + path + "' has an empty field name; write names separated by single dots";
    seg.name = part;
    out->push_back(seg);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return "";
}

std::string FieldNames(const Descriptor* d) {
  std::string names;
  for (int i = 0; i < d->field_count(); ++i) names += (i ? ", " : "") + d->field(i)->json_name();
  return names;
}

const FieldDescriptor* FieldByJsonName(const Descriptor* d, const std::string& name) {
  for (int i = 0; i < d->field_count(); ++i) {
    if (d->field(i)->json_name() == name) return d->field(i);
  }
  return nullptr;
}

// The name a case file uses for the message at this level ("the case", "tubeGrid").
std::string Where(const std::string& prefix) { return prefix.empty() ? "the case" : prefix; }

const char* TypeWord(const FieldDescriptor* f) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT:
      return "a number, e.g. 0.12";
    case FieldDescriptor::CPPTYPE_INT32:
    case FieldDescriptor::CPPTYPE_INT64:
      return "an integer, e.g. 4";
    case FieldDescriptor::CPPTYPE_UINT32:
    case FieldDescriptor::CPPTYPE_UINT64:
      return "a non-negative integer, e.g. 4";
    case FieldDescriptor::CPPTYPE_BOOL:
      return "true or false";
    case FieldDescriptor::CPPTYPE_ENUM:
      return "one of its names";
    default:
      return "text";
  }
}

template <typename T>
bool ParseInteger(const std::string& text, T* out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return !text.empty() && ec == std::errc() && ptr == text.data() + text.size();
}

// Sets `field` of `m` (element `index` of a list when index >= 0) from `text`.
std::string SetScalar(Message* m, const FieldDescriptor* f, int index, const std::string& path,
                      const std::string& text) {
  const Reflection* r = m->GetReflection();
  const bool list = index >= 0;
  const std::string bad = "'" + text + "' is not a value of " + path + ", which takes " + TypeWord(f);
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT: {
      char* end = nullptr;
      const double v = text.empty() ? 0 : std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return bad;
      if (f->cpp_type() == FieldDescriptor::CPPTYPE_FLOAT) {
        list ? r->SetRepeatedFloat(m, f, index, static_cast<float>(v)) : r->SetFloat(m, f, static_cast<float>(v));
      } else {
        list ? r->SetRepeatedDouble(m, f, index, v) : r->SetDouble(m, f, v);
      }
      return "";
    }
    case FieldDescriptor::CPPTYPE_INT32: {
      int32_t v = 0;
      if (!ParseInteger(text, &v)) return bad;
      list ? r->SetRepeatedInt32(m, f, index, v) : r->SetInt32(m, f, v);
      return "";
    }
    case FieldDescriptor::CPPTYPE_INT64: {
      int64_t v = 0;
      if (!ParseInteger(text, &v)) return bad;
      list ? r->SetRepeatedInt64(m, f, index, v) : r->SetInt64(m, f, v);
      return "";
    }
    case FieldDescriptor::CPPTYPE_UINT32: {
      uint32_t v = 0;
      if (!ParseInteger(text, &v)) return bad;
      list ? r->SetRepeatedUInt32(m, f, index, v) : r->SetUInt32(m, f, v);
      return "";
    }
    case FieldDescriptor::CPPTYPE_UINT64: {
      uint64_t v = 0;
      if (!ParseInteger(text, &v)) return bad;
      list ? r->SetRepeatedUInt64(m, f, index, v) : r->SetUInt64(m, f, v);
      return "";
    }
    case FieldDescriptor::CPPTYPE_BOOL: {
      if (text != "true" && text != "false") return bad;
      list ? r->SetRepeatedBool(m, f, index, text == "true") : r->SetBool(m, f, text == "true");
      return "";
    }
    case FieldDescriptor::CPPTYPE_ENUM: {
      const EnumValueDescriptor* e = f->enum_type()->FindValueByName(text);
      if (e == nullptr) {
        std::string names;
        for (int i = 0; i < f->enum_type()->value_count(); ++i) {
          names += (i ? ", " : "") + f->enum_type()->value(i)->name();
        }
        return "'" + text + "' is not a value of " + path + "; use one of " + names;
      }
      list ? r->SetRepeatedEnum(m, f, index, e) : r->SetEnum(m, f, e);
      return "";
    }
    case FieldDescriptor::CPPTYPE_STRING: {
      // A value typed with JSON quotes means the text inside them.
      std::string s = text;
      if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
      list ? r->SetRepeatedString(m, f, index, s) : r->SetString(m, f, s);
      return "";
    }
    case FieldDescriptor::CPPTYPE_MESSAGE:
      break;
  }
  return path + " is not a single value";
}

// SetCaseField's work: "" when set, else what is wrong.
std::string SetField(hxdem::v1::Case* c, const std::string& path, const std::string& value) {
  std::vector<Segment> segments;
  if (std::string why = SplitPath(path, &segments); !why.empty()) return why;
  Message* m = c;
  std::string prefix;  // the path so far, in JSON names
  for (size_t k = 0; k < segments.size(); ++k) {
    const Segment& seg = segments[k];
    const Descriptor* d = m->GetDescriptor();
    const FieldDescriptor* f = FieldByJsonName(d, seg.name);
    if (f == nullptr) f = d->FindFieldByName(seg.name);  // proto names (time_scale) too
    if (f == nullptr) {
      return Where(prefix) + " has no field '" + seg.name + "' (in '" + path + "'); its fields are " +
             FieldNames(d);
    }
    const std::string here = (prefix.empty() ? "" : prefix + ".") + f->json_name();
    const Reflection* r = m->GetReflection();
    const bool last = k + 1 == segments.size();
    if (f->is_repeated()) {
      if (seg.index < 0) {
        return here + " is a list; sweep one element of it, e.g. " + here + "[0]" +
               (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE ? "." + f->message_type()->field(0)->json_name()
                                                                   : "");
      }
      const int size = r->FieldSize(*m, f);
      if (seg.index >= size) {
        return here + "[" + std::to_string(seg.index) + "] does not exist: the base case's " + here + " has " +
               std::to_string(size) + (size == 1 ? " element" : " elements") + " (indices from 0)";
      }
    } else if (seg.index >= 0) {
      return here + " is not a list; drop the [" + std::to_string(seg.index) + "]";
    }
    std::string shown = here;
    if (seg.index >= 0) shown.append("[").append(std::to_string(seg.index)).append("]");
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last) {
        return shown + " is a group of fields; sweep one of them, e.g. " + shown + "." +
               f->message_type()->field(0)->json_name() + " (fields: " + FieldNames(f->message_type()) + ")";
      }
      m = f->is_repeated() ? r->MutableRepeatedMessage(m, f, seg.index) : r->MutableMessage(m, f);
      prefix = shown;
      continue;
    }
    if (!last) return shown + " is a single value and has no field '" + segments[k + 1].name + "'";
    return SetScalar(m, f, seg.index, shown, value);
  }
  return "";  // unreachable: SplitPath returns at least one segment
}

}  // namespace

Status SetCaseField(hxdem::v1::Case* c, const std::string& path, const std::string& value) {
  const std::string why = SetField(c, path, value);
  return why.empty() ? Status::Ok() : Status::InvalidArgument(why);
}

std::string VariantName(const std::vector<SweepAxis>& axes, const std::vector<std::string>& values) {
  std::string name;
  for (size_t i = 0; i < axes.size() && i < values.size(); ++i) {
    name += (i ? ", " : "") + axes[i].field + "=" + values[i];
  }
  return name;
}

SweepOrViolations ExpandSweep(const hxdem::v1::Case& base, const std::vector<SweepAxis>& axes) {
  std::vector<Violation> problems;
  if (axes.empty()) {
    return std::vector<Violation>{
        {"sweep", "a sweep needs at least one swept field, e.g. --sweep timeScale=1000,300"}};
  }
  std::set<std::string> fields;
  int64_t variants = 1;
  for (size_t i = 0; i < axes.size(); ++i) {
    const std::string where = "sweep[" + std::to_string(i) + "]";
    const SweepAxis& axis = axes[i];
    if (!fields.insert(axis.field).second) {
      problems.push_back({where, axis.field + " is swept twice; give all its values in one list"});
    }
    if (axis.values.empty()) {
      problems.push_back(
          {where, axis.field + " has no values; give one or more, e.g. " + axis.field + "=1,2"});
    }
    std::set<std::string> seen;
    for (const std::string& v : axis.values) {
      if (v.empty()) {
        problems.push_back({where, axis.field + " has an empty value; remove the extra comma"});
      } else if (!seen.insert(v).second) {
        problems.push_back(
            {where, axis.field + " lists the value " + v + " twice; each variant must differ"});
      }
      // Type and path checked on a copy of the base: one message per bad value.
      hxdem::v1::Case probe = base;
      if (Status set = SetCaseField(&probe, axis.field, v); !set.ok()) {
        problems.push_back({where, set.message()});
        break;  // a wrong path is wrong for every value
      }
    }
    variants *= std::max<int64_t>(1, static_cast<int64_t>(axis.values.size()));
    variants = std::min<int64_t>(variants, int64_t{1} << 40);
  }
  if (variants > kMaxSweepVariants) {
    std::string sizes;
    for (const SweepAxis& a : axes) sizes += (sizes.empty() ? "" : " x ") + std::to_string(a.values.size());
    problems.push_back({"sweep", "the sweep makes " + std::to_string(variants) + " variants (" + sizes +
                                     "); at most " + std::to_string(kMaxSweepVariants) +
                                     " per sweep: split it into several sweeps or sweep fewer values"});
  }
  if (!problems.empty()) return problems;

  std::vector<SweepVariant> out;
  std::vector<size_t> at(axes.size(), 0);  // an odometer over the value lists
  for (;;) {
    SweepVariant v;
    v.c = base;
    for (size_t i = 0; i < axes.size(); ++i) {
      v.values.push_back(axes[i].values[at[i]]);
      (void)SetCaseField(&v.c, axes[i].field, axes[i].values[at[i]]);  // checked above
    }
    out.push_back(std::move(v));
    size_t i = axes.size();
    while (i > 0 && ++at[i - 1] == axes[i - 1].values.size()) at[--i] = 0;
    if (i == 0) return out;
  }
}

SweepOrViolations ValidateSweep(const hxdem::v1::Case& base, const std::vector<SweepAxis>& axes,
                                const Limits& limits) {
  SweepOrViolations expanded = ExpandSweep(base, axes);
  if (!expanded.ok()) return expanded;
  std::vector<SweepVariant> variants = std::move(expanded).value();
  std::vector<Violation> problems;
  for (size_t k = 0; k < variants.size(); ++k) {
    const std::string name = "variant " + std::to_string(k + 1) + " of " + std::to_string(variants.size()) +
                             " (" + VariantName(axes, variants[k].values) + "): ";
    for (Violation v : ValidateCase(variants[k].c, limits)) {
      v.description = name + v.description;
      problems.push_back(std::move(v));
    }
  }
  if (!problems.empty()) return problems;
  return variants;
}

}  // namespace hxdem::casefile
