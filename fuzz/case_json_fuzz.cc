// libFuzzer target: a case file's text through everything SubmitJob and
// `hxdem validate` do with untrusted input: JSON parsing (with unknown-field
// detection), validation against the default limits (estimates included),
// then the canonical JSON and hash of a valid case, which must parse again to
// the same case. Any crash, sanitizer report or broken round trip is a bug.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "hxdem/case/case_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 64 * 1024) return 0;  // hxdem reads case files of a few KB
  const std::string text(reinterpret_cast<const char*>(data), size);
  const hxdem::casefile::CaseOrViolations parsed = hxdem::casefile::ParseCaseJson(text);
  if (!parsed.ok()) {
    if (parsed.error().empty()) std::abort();  // a refusal must say why
    (void)hxdem::casefile::FormatViolations(parsed.error());
    return 0;
  }
  const hxdem::v1::Case& c = *parsed;
  const std::vector<hxdem::casefile::Violation> violations =
      hxdem::casefile::ValidateCase(c, hxdem::casefile::Limits{});
  (void)hxdem::casefile::FormatViolations(violations);
  if (!violations.empty()) return 0;
  const std::string canonical = hxdem::casefile::CaseToJson(c);
  const hxdem::casefile::CaseOrViolations again = hxdem::casefile::ParseCaseJson(canonical);
  if (!again.ok()) std::abort();
  if (hxdem::casefile::CaseHash(*again) != hxdem::casefile::CaseHash(c)) std::abort();
  return 0;
}
