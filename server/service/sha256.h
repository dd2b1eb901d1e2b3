// SHA-256 (FIPS 180-4), for the checksum DownloadArtifact sends with a result
// file. Written here because the server has no crypto dependency (OpenSSL is
// not linked); it is a checksum against transfer corruption, not a security
// boundary, so no constant-time care is taken.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hxdem/status.h"

namespace hxdem::server {

// Incremental hasher: Update() any number of times, then Final() once.
// Not thread-safe; cheap to copy.
class Sha256 {
 public:
  Sha256();
  void Update(const void* data, size_t size);
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }
  // The digest of everything passed to Update. REQUIRES: called once; the
  // object is spent afterwards.
  std::array<uint8_t, 32> Final();
  // Final() as 64 lowercase hex characters.
  std::string FinalHex();

 private:
  void Compress(const uint8_t block[64]);

  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buffer_;
  size_t buffered_ = 0;      // bytes waiting in buffer_
  uint64_t total_bytes_ = 0; // message length so far [bytes]
};

// SHA-256 of `bytes`, lowercase hex.
std::string Sha256Hex(std::string_view bytes);

struct FileDigest {
  int64_t size = 0;    // [bytes]
  std::string sha256;  // lowercase hex
};

// Streams the file at `path` through SHA-256. kNotFound if it cannot be
// opened, kInternal on a read error; both messages name the path.
Result<FileDigest> Sha256File(const std::string& path);

}  // namespace hxdem::server
