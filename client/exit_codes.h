// Process exit codes of `hxdem`, the contract scripts rely on.
//
// Documented in `hxdem --help` and client/README.md; keep all three in step.
#pragma once

namespace hxdem::cli {

enum class ExitCode : int {
  kOk = 0,
  kUsage = 1,         // bad command line
  kInvalidCase = 2,   // the case file failed validation (local or server-side)
  kJobFailed = 3,     // the job ended in FAILED
  kJobCancelled = 4,  // the job ended in CANCELLED
  kUnreachable = 5,   // no server answered at the address
  kNotFound = 6,      // unknown job id (or artifact)
  kServerError = 7,   // any other error reported by the server or the transport
  kReportFailed = 8,  // report/compare: python3 or its packages missing, or the report script failed
};

inline int ToInt(ExitCode c) { return static_cast<int>(c); }

}  // namespace hxdem::cli
