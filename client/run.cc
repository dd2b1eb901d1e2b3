#include "client/run.h"

#include <fstream>
#include <sstream>
#include <type_traits>
#include <variant>

#include "client/args.h"
#include "client/commands.h"
#include "client/help.h"

namespace hxdem::cli {

void PrintError(std::ostream& err, const std::string& message) {
  std::istringstream lines(message);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    err << (first ? "hxdem: " : "  ") << line << '\n';
    first = false;
  }
  err.flush();
}

namespace {

// The exit code of a command's outcome, its error on stderr.
int Report(const CommandStatus& s, std::ostream& err) {
  if (s.ok()) return ToInt(ExitCode::kOk);
  PrintError(err, s.error().message);
  return ToInt(s.error().code);
}

}  // namespace

int RunCli(const std::vector<std::string>& args, const ClientEnv& env, std::ostream& out,
           std::ostream& err, bool out_is_terminal) {
  const CliResult<CommandLine> parsed = ParseCommandLine(args, env);
  if (!parsed.ok()) {
    const CliError& e = parsed.error();
    if (e.message.empty()) {
      err << HelpText("");  // bare `hxdem`
    } else {
      PrintError(err, e.message);
    }
    return ToInt(e.code);
  }
  const CommandLine& cl = *parsed;
  const Io io{out, err, out_is_terminal};

  if (const auto* help = std::get_if<HelpArgs>(&cl.args)) {
    out << HelpText(help->topic);
    return ToInt(ExitCode::kOk);
  }
  SessionOptions options;
  options.token = cl.token;
  if (!cl.ca.empty()) {
    std::ifstream ca(cl.ca, std::ios::binary);
    std::ostringstream pem;
    if (ca) pem << ca.rdbuf();
    if (!ca || pem.str().empty()) {
      PrintError(err, "cannot read the CA file " + cl.ca +
                          " (--ca / HXDEM_CA): give the PEM certificate that signed the server's");
      return ToInt(ExitCode::kUsage);
    }
    options.tls = true;
    options.ca_pem = pem.str();
  }
  Session session(cl.server, options);
  const CommandStatus s = std::visit(
      [&](const auto& a) -> CommandStatus {
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, SubmitArgs>) return RunSubmit(a, session, io);
        if constexpr (std::is_same_v<T, ListArgs>) return RunList(a, session, io);
        if constexpr (std::is_same_v<T, StatusArgs>) return RunStatus(a, session, io);
        if constexpr (std::is_same_v<T, WatchArgs>) return RunWatch(a, session, io);
        if constexpr (std::is_same_v<T, CancelArgs>) return RunCancel(a, session, io);
        if constexpr (std::is_same_v<T, DeleteArgs>) return RunDelete(a, session, io);
        if constexpr (std::is_same_v<T, InfoArgs>) return RunInfo(a, session, io);
        if constexpr (std::is_same_v<T, ResultsArgs>) return RunResults(a, session, io);
        if constexpr (std::is_same_v<T, FetchArgs>) return RunFetch(a, session, io);
        if constexpr (std::is_same_v<T, ReportArgs>) return RunReport(a, session, io);
        if constexpr (std::is_same_v<T, CompareArgs>) return RunCompare(a, session, io);
        if constexpr (std::is_same_v<T, ValidateArgs>) return RunValidate(a, session, io);
        return {};  // help was handled above
      },
      cl.args);
  return Report(s, err);
}

}  // namespace hxdem::cli
