#include "server/service/download_reactor.h"

#include <cerrno>
#include <cstring>

namespace hxdem::server {

DownloadReactor* DownloadReactor::Failed(const grpc::Status& status) {
  auto* reactor = new DownloadReactor();
  reactor->Finish(status);
  return reactor;
}

DownloadReactor::DownloadReactor(const std::string& path, const v1::ArtifactInfo& info)
    : path_(path), info_(info) {
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) {
    Finish(grpc::Status(grpc::StatusCode::DATA_LOSS,
                        "the result file " + path + " of this job cannot be opened on the server (" +
                            std::strerror(errno) + "); the job must be run again"));
    return;
  }
  // Each gRPC call runs its reactor's callbacks one at a time, so the first
  // write may start from the constructor.
  WriteNext();
}

void DownloadReactor::OnWriteDone(bool ok) {
  if (!ok) {
    Finish(grpc::Status(grpc::StatusCode::CANCELLED, "download cancelled by the client"));
    return;
  }
  WriteNext();
}

void DownloadReactor::WriteNext() {
  chunk_.Clear();
  std::string* data = chunk_.mutable_data();
  data->resize(kChunkBytes);
  const size_t n = std::fread(data->data(), 1, kChunkBytes, file_.get());
  data->resize(n);
  if (std::ferror(file_.get())) {
    Finish(grpc::Status(grpc::StatusCode::DATA_LOSS, "read error in " + path_ + " at byte " +
                                                         std::to_string(offset_)));
    return;
  }
  const bool first = !sent_first_;
  if (n == 0 && !first) {
    if (offset_ != info_.size()) {
      Finish(grpc::Status(grpc::StatusCode::DATA_LOSS,
                          path_ + " has " + std::to_string(offset_) + " bytes but " +
                              std::to_string(info_.size()) +
                              " were recorded when the job finished: the file changed on the "
                              "server; run the job again"));
      return;
    }
    Finish(grpc::Status::OK);
    return;
  }
  if (first) {
    sent_first_ = true;
    chunk_.set_total_size(info_.size());
    chunk_.set_sha256(info_.sha256());
    chunk_.set_filename(info_.filename());
  }
  chunk_.set_offset(offset_);
  offset_ += static_cast<int64_t>(n);
  StartWrite(&chunk_);
}

}  // namespace hxdem::server

