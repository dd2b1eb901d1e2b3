// `hxdem results ID [--format table|json|csv]`.

#include "client/commands.h"
#include "client/results_format.h"

namespace hxdem::cli {

CommandStatus RunResults(const ResultsArgs& args, Session& session, const Io& io) {
  hxdem::v1::GetResultsRequest request;
  request.set_job_id(args.job_id);
  hxdem::v1::JobResults results;
  const grpc::Status status = session.Unary(&hxdem::v1::Simulations::Stub::GetResults, request, &results);
  if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
    return NotReadyError(args.job_id, status, session);
  }
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "get the results of job " + args.job_id);
  switch (args.format) {
    case OutputFormat::kTable:
      io.out << FormatResultsTable(results);
      break;
    case OutputFormat::kCsv:
      io.out << FormatResultsCsv(results);
      break;
    case OutputFormat::kJson: {
      const std::string json = FormatResultsJson(results);
      if (json.empty()) return CliError{ExitCode::kServerError, "the results could not be written as JSON"};
      io.out << json;
      break;
    }
  }
  return {};
}

}  // namespace hxdem::cli
