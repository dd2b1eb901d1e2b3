// `hxdem validate CASE.json`: the server's checks, offline.

#include <cerrno>
#include <cstring>
#include <fstream>

#include "client/commands.h"
#include "hxdem/case/case_file.h"

namespace hxdem::cli {

CliError InvalidCaseError(const std::string& path, const std::vector<casefile::Violation>& violations) {
  return {ExitCode::kInvalidCase, casefile::InvalidCaseMessage(path, violations)};
}

CliResult<hxdem::v1::Case> LoadCase(const std::string& path) {
  // A path that cannot be opened is a command-line mistake (exit 1), not an
  // invalid case (exit 2): say so before the case library reads it.
  if (!std::ifstream(path).is_open()) {
    return CliError::Usage("cannot open case file " + path + ": " + std::strerror(errno) +
                           "; check the path");
  }
  casefile::CaseOrViolations c = casefile::LoadCaseFile(path);
  if (!c.ok()) return InvalidCaseError(path, c.error());
  return std::move(c).value();
}

CommandStatus RunValidate(const ValidateArgs& args, const Io& io) {
  const CliResult<hxdem::v1::Case> loaded = LoadCase(args.case_path);
  if (!loaded.ok()) return loaded.error();
  const hxdem::v1::Case& c = *loaded;
  // The server's default limits; a server started with other limits may
  // still refuse a case that passes here, and says so on submit.
  const std::vector<casefile::Violation> violations = casefile::ValidateCase(c, casefile::Limits{});
  if (!violations.empty()) return InvalidCaseError(args.case_path, violations);
  io.out << args.case_path << ": valid (about " << casefile::EstimateParticleCount(c) << " particles, "
         << casefile::EstimateStepCount(c) << " time steps)\n";
  return {};
}

}  // namespace hxdem::cli
