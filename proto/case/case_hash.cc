// CaseHash: FNV-1a 64 over the deterministic serialization.
//
// Why FNV-1a: the hash identifies a case (stored alongside its results), it
// is not a security boundary, and FNV-1a is a few lines with no dependency.
// Deterministic serialization fixes the byte order of anything the wire
// format leaves open (map entries), so equal messages hash equally.
#include <cstdint>
#include <cstdio>
#include <string>

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "hxdem/case/case_file.h"

namespace hxdem::casefile {
namespace {

constexpr uint64_t kFnvOffsetBasis = 14695981039346656037ull;
constexpr uint64_t kFnvPrime = 1099511628211ull;

uint64_t Fnv1a64(const std::string& bytes) {
  uint64_t h = kFnvOffsetBasis;
  for (unsigned char b : bytes) {
    h ^= b;
    h *= kFnvPrime;
  }
  return h;
}

}  // namespace

std::string CaseHash(const hxdem::v1::Case& c) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream raw(&bytes);
    google::protobuf::io::CodedOutputStream coded(&raw);
    coded.SetSerializationDeterministic(true);
    c.SerializeToCodedStream(&coded);
  }  // the coded stream flushes into `bytes` when destroyed
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(Fnv1a64(bytes)));
  return hex;
}

}  // namespace hxdem::casefile
