// `hxdem validate CASE.json [--sweep F=V1,V2]...`: the server's checks, offline.

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>

#include "client/commands.h"
#include "hxdem/case/case_file.h"
#include "hxdem/case/case_sweep.h"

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

CommandStatus RunValidate(const ValidateArgs& args, Session& session, const Io& io) {
  const CliResult<hxdem::v1::Case> loaded = LoadCase(args.case_path);
  if (!loaded.ok()) return loaded.error();
  const hxdem::v1::Case& c = *loaded;
  // The limits of the server this client talks to (GetServerInfo), so that
  // a case valid here is accepted there; with no server to ask, the
  // defaults, and the output says so.
  casefile::Limits limits;
  std::string against;
  {
    hxdem::v1::ServerInfo info;
    grpc::ClientContext ctx;
    session.PrepareUnary(&ctx);
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
    const grpc::Status asked = session.stub().GetServerInfo(&ctx, hxdem::v1::GetServerInfoRequest(), &info);
    if (asked.ok()) {
      limits.max_particles = info.max_particles();
      limits.max_steps = info.max_steps();
      if (info.max_job_memory() > 0) limits.max_job_memory = info.max_job_memory();
      against = "the limits of the server at " + session.address();
    } else {
      against = "the default limits: the server at " + session.address() + " did not answer (" +
                asked.error_message() + ")";
    }
  }
  const auto refused = [&against](const std::string& what, const std::vector<casefile::Violation>& v) {
    CliError e = InvalidCaseError(what, v);
    e.message += "\n(checked against " + against + ")";
    return e;
  };
  if (!args.sweeps.empty()) {
    std::vector<casefile::SweepAxis> axes;
    for (const SweepArg& s : args.sweeps) axes.push_back({s.field, s.values});
    const casefile::SweepOrViolations variants = casefile::ValidateSweep(c, axes, limits);
    if (!variants.ok()) return refused(args.case_path + " swept", variants.error());
    io.out << args.case_path << ": valid, and every one of its " << variants->size()
           << " sweep variants (checked against " << against << ")\n";
    return {};
  }
  const std::vector<casefile::Violation> violations = casefile::ValidateCase(c, limits);
  if (!violations.empty()) return refused(args.case_path, violations);
  io.out << args.case_path << ": valid (about " << casefile::EstimateParticleCount(c) << " particles, "
         << casefile::EstimateStepCount(c) << " time steps; checked against " << against << ")\n";
  return {};
}

}  // namespace hxdem::cli
