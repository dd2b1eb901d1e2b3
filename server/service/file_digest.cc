#include "server/service/file_digest.h"

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "hxdem/common/sha256.h"

namespace hxdem::server {

Result<FileDigest> Sha256File(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) {
    return Status::NotFound("cannot open " + path + " to compute its SHA-256: " + std::strerror(errno));
  }
  common::Sha256 hasher;
  FileDigest digest;
  std::array<char, 1 << 16> chunk;  // 64 KiB reads: few syscalls, small stack
  size_t n;
  while ((n = std::fread(chunk.data(), 1, chunk.size(), file.get())) > 0) {
    hasher.Update(chunk.data(), n);
    digest.size += static_cast<int64_t>(n);
  }
  if (std::ferror(file.get())) {
    return Status::Internal("read error in " + path + " while computing its SHA-256");
  }
  digest.sha256 = hasher.FinalHex();
  return digest;
}

}  // namespace hxdem::server
