// DownloadReactor: one DownloadArtifact stream (callback API).
//
// Reads the file in 64 KiB chunks, one write in flight, so memory per
// download stays at one chunk whatever the file size. The first chunk carries
// the total size, SHA-256 and file name (computed when the job finished, not
// here on a gRPC thread). Deletes itself in OnDone.
#pragma once

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "hxdem/v1/service.pb.h"

namespace hxdem::server {

class DownloadReactor final : public grpc::ServerWriteReactor<v1::ArtifactChunk> {
 public:
  static constexpr size_t kChunkBytes = 64 * 1024;

  // Streams `path`. `info` (size, sha256, filename) goes into the first chunk;
  // if the file cannot be opened or its size differs from info.size, the
  // stream ends with an error that names the path.
  DownloadReactor(const std::string& path, const v1::ArtifactInfo& info);
  // Ends the stream with `status` without sending anything.
  static DownloadReactor* Failed(const grpc::Status& status);

  void OnWriteDone(bool ok) override;
  void OnCancel() override {}  // the in-flight write fails; OnWriteDone finishes
  void OnDone() override { delete this; }

 private:
  DownloadReactor() = default;
  // Fills chunk_ with the next piece and writes it, or finishes at the end.
  void WriteNext();

  std::unique_ptr<FILE, int (*)(FILE*)> file_{nullptr, &std::fclose};
  std::string path_;
  v1::ArtifactInfo info_;
  int64_t offset_ = 0;  // bytes sent so far
  bool sent_first_ = false;  // the metadata chunk went out (an empty file gets one, empty)
  v1::ArtifactChunk chunk_;
};

}  // namespace hxdem::server
