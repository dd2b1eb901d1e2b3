// `hxdem validate CASE.json`: the server's checks, offline.

#include <cerrno>
#include <cstring>
#include <fstream>

#include "commands.h"
#include "hxdem/case/case_file.h"

namespace hxdem::cli {

CliError InvalidCaseError(const std::string& path, const std::vector<casefile::Violation>& violations) {
  const size_t n = violations.size();
  return {ExitCode::kInvalidCase, path + " is not a valid case (" + std::to_string(n) +
                                      (n == 1 ? " problem" : " problems") + "):\n" +
                                      casefile::FormatViolations(violations)};
}

CommandStatus LoadCase(const std::string& path, hxdem::v1::Case* out) {
  // A path that cannot be opened is a command-line mistake (exit 1), not an
  // invalid case (exit 2): say so before the case library reads it.
  if (!std::ifstream(path).is_open()) {
    return CliError::Usage("cannot open case file " + path + ": " + std::strerror(errno) +
                           "; check the path");
  }
  std::vector<casefile::Violation> violations;
  if (!casefile::LoadCaseFile(path, out, &violations)) return InvalidCaseError(path, violations);
  return std::nullopt;
}

CommandStatus RunValidate(const ValidateArgs& args, const Io& io) {
  hxdem::v1::Case c;
  if (CommandStatus s = LoadCase(args.case_path, &c)) return s;
  // The server's default limits; a server started with other limits may
  // still refuse a case that passes here, and says so on submit.
  const std::vector<casefile::Violation> violations = casefile::ValidateCase(c, casefile::Limits{});
  if (!violations.empty()) return InvalidCaseError(args.case_path, violations);
  io.out << args.case_path << ": valid (about " << casefile::EstimateParticleCount(c) << " particles, "
         << casefile::EstimateStepCount(c) << " time steps)\n";
  return std::nullopt;
}

}  // namespace hxdem::cli
