// `hxdem fetch ID --out FILE.h5`: download the job's HDF5 result file.
//
// The bytes go to FILE.h5.part and become FILE.h5 only after the size and the
// SHA-256 announced in the first chunk have been checked, so FILE.h5 either
// does not exist or is complete and intact; a failed download leaves no
// .part behind.

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "client/commands.h"
#include "hxdem/common/sha256.h"

namespace hxdem::cli {
namespace {

// Removes the partial file on every early return.
class PartFile {
 public:
  explicit PartFile(std::string path) : path_(std::move(path)) {}
  ~PartFile() {
    if (!committed_) {
      stream_.close();
      std::error_code ignored;
      std::filesystem::remove(path_, ignored);
    }
  }
  bool Open() {
    stream_.open(path_, std::ios::binary | std::ios::trunc);
    return stream_.is_open();
  }
  std::ofstream& stream() { return stream_; }
  const std::string& path() const { return path_; }
  // Closes and renames onto `final_path`; returns "" or why it failed.
  std::string CommitTo(const std::string& final_path) {
    stream_.close();
    if (stream_.fail()) return "cannot finish writing " + path_ + " (disk full?)";
    std::error_code ec;
    std::filesystem::rename(path_, final_path, ec);
    if (ec) return "cannot rename " + path_ + " to " + final_path + ": " + ec.message();
    committed_ = true;
    return "";
  }

 private:
  std::string path_;
  std::ofstream stream_;
  bool committed_ = false;
};

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

CommandStatus RunFetch(const FetchArgs& args, Session& session, const Io& io) {
  PartFile part(args.out_path + ".part");
  if (!part.Open()) {
    return CliError::Usage("cannot write " + part.path() + ": " + std::strerror(errno) +
                           "; choose a writable --out path");
  }

  grpc::ClientContext ctx;
  session.PrepareStream(&ctx);
  hxdem::v1::DownloadArtifactRequest request;
  request.set_job_id(args.job_id);
  std::unique_ptr<grpc::ClientReader<hxdem::v1::ArtifactChunk>> reader =
      session.stub().DownloadArtifact(&ctx, request);

  common::Sha256 hash;
  int64_t written = 0;
  int64_t expected_size = -1;
  std::string expected_sha;
  std::string filename;
  hxdem::v1::ArtifactChunk chunk;
  std::string corruption;  // set on the first inconsistency; the stream is then abandoned
  while (reader->Read(&chunk)) {
    if (expected_size < 0) {
      expected_size = chunk.total_size();
      expected_sha = Lower(chunk.sha256());
      filename = chunk.filename();
    }
    if (chunk.offset() != written) {
      corruption = "chunk at byte " + std::to_string(chunk.offset()) + " where byte " + std::to_string(written) +
                   " was due";
      break;
    }
    part.stream().write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    if (!part.stream()) {
      ctx.TryCancel();
      (void)reader->Finish();
      return CliError{ExitCode::kUsage, "cannot write " + part.path() + " (disk full?)"};
    }
    hash.Update(chunk.data());
    written += static_cast<int64_t>(chunk.data().size());
  }
  if (!corruption.empty()) {
    ctx.TryCancel();
    (void)reader->Finish();
    return CliError{ExitCode::kServerError,
                    "download of job " + args.job_id + " is corrupt (" + corruption + "); run the fetch again"};
  }
  const grpc::Status status = reader->Finish();
  if (status.error_code() == grpc::StatusCode::FAILED_PRECONDITION) {
    return NotReadyError(args.job_id, status, session);
  }
  if (!status.ok()) return session.ErrorFrom(status, RpcKind::kOther, "download the artifact of job " + args.job_id);
  if (expected_size < 0) {
    return CliError{ExitCode::kServerError, "the server sent no data for job " + args.job_id};
  }
  if (written != expected_size) {
    return CliError{ExitCode::kServerError, "download of job " + args.job_id + " is incomplete: got " +
                                                std::to_string(written) + " of " + std::to_string(expected_size) +
                                                " bytes; run the fetch again"};
  }
  const std::string actual_sha = hash.FinalHex();
  if (actual_sha != expected_sha) {
    return CliError{ExitCode::kServerError, "download of job " + args.job_id + " failed its checksum: SHA-256 " +
                                                actual_sha + ", the server announced " + expected_sha +
                                                "; run the fetch again"};
  }
  if (std::string why = part.CommitTo(args.out_path); !why.empty()) return CliError::Usage(why);
  io.out << "wrote " << args.out_path << " (" << written << " bytes, sha256 " << actual_sha << " verified)\n";
  return {};
}

}  // namespace hxdem::cli
