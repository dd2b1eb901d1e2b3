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
  hxdem::v1::Case c;
  std::vector<hxdem::casefile::Violation> errors;
  if (!hxdem::casefile::ParseCaseJson(text, &c, &errors)) {
    if (errors.empty()) std::abort();  // a refusal must say why
    (void)hxdem::casefile::FormatViolations(errors);
    return 0;
  }
  const std::vector<hxdem::casefile::Violation> violations =
      hxdem::casefile::ValidateCase(c, hxdem::casefile::Limits{});
  (void)hxdem::casefile::FormatViolations(violations);
  if (!violations.empty()) return 0;
  const std::string canonical = hxdem::casefile::CaseToJson(c);
  hxdem::v1::Case again;
  std::vector<hxdem::casefile::Violation> again_errors;
  if (!hxdem::casefile::ParseCaseJson(canonical, &again, &again_errors)) std::abort();
  if (hxdem::casefile::CaseHash(again) != hxdem::casefile::CaseHash(c)) std::abort();
  return 0;
}
