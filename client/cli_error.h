// CliError: why a command failed, as a returned value; the error of the
// CLI's Results (hxdem::Result from common/).
//
// A Status has no exit code, so the CLI's error is this: exactly what `main`
// needs, the exit code and the text for stderr. An empty `message` means
// "already reported" (e.g. a validation listing was printed line by line).
#pragma once

#include <string>
#include <utility>

#include "client/exit_codes.h"
#include "hxdem/common/status.h"

namespace hxdem::cli {

struct CliError {
  ExitCode code = ExitCode::kServerError;
  std::string message;

  static CliError Usage(std::string m) { return {ExitCode::kUsage, std::move(m)}; }
};

// A value, or the CliError that says why there is none.
template <typename T>
using CliResult = Result<T, CliError>;

// What a command (or a step of one) returns: ok, or the CliError that main
// reports on stderr and turns into the exit code.
using CommandStatus = Result<void, CliError>;

}  // namespace hxdem::cli
