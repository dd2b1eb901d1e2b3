// RunCli: the whole `hxdem` program as a function, for main() and for tests.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "client/args.h"

namespace hxdem::cli {

// Parses `args` (argv without the program name), runs the command and returns
// the process exit code (see exit_codes.h). Errors are printed to `err` as
// "hxdem: <message>", continuation lines (e.g. one per case violation)
// indented by two spaces. `env` holds $HXDEM_SERVER, $HXDEM_TOKEN, $HXDEM_CA.
int RunCli(const std::vector<std::string>& args, const ClientEnv& env, std::ostream& out,
           std::ostream& err, bool out_is_terminal);

// Writes `message` in the error layout described above.
void PrintError(std::ostream& err, const std::string& message);

}  // namespace hxdem::cli
