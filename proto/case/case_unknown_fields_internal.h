// Unknown fields of a case file, found by walking the JSON against the
// message descriptors; not part of the API (ParseCaseJson uses it).
//
// protobuf's JSON parser stops at the first unknown field and describes it in
// free text that loses the name when it is not plain identifier text (e.g.
// "wid-ht"). Walking the document ourselves gives every unknown field with
// its full path, and a spelling suggestion where a known name is close.
#pragma once

#include <google/protobuf/descriptor.h>

#include <string>
#include <string_view>
#include <vector>

#include "hxdem/case/case_file.h"

namespace hxdem::casefile {

// One violation per key of `json` that names no field of `root` (or of the
// nested message at that place): depth first, keys sorted within an object. Field paths use the JSON names of
// the known parents and the key as written, e.g. "exchanger.widht", "tubes[2].zz". Empty when there are none
// or when `json` is not valid JSON (the caller reports the parse error).
std::vector<Violation> FindUnknownFields(const std::string& json, const google::protobuf::Descriptor& root);

// Optimal-string-alignment edit distance, case-insensitive: insertions,
// deletions, substitutions and swaps of adjacent characters cost 1.
size_t SpellingDistance(std::string_view a, std::string_view b);

}  // namespace hxdem::casefile
