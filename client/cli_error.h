// CliError: why a command failed, as a returned value.
//
// The client does not depend on the engine, so it cannot use hxdem::Status;
// this carries exactly what `main` needs: the exit code and the text for
// stderr. An empty `message` means "already reported" (e.g. a validation
// listing was printed line by line).
#pragma once

#include <string>
#include <utility>

#include "exit_codes.h"

namespace hxdem::cli {

struct CliError {
  ExitCode code = ExitCode::kServerError;
  std::string message;

  static CliError Usage(std::string m) { return {ExitCode::kUsage, std::move(m)}; }
};

}  // namespace hxdem::cli
