// SHA-256 (FIPS 180-4), shared by the server (the checksum DownloadArtifact
// sends with a result file) and the client (`hxdem fetch` verifies it).
//
// Written here rather than taken from OpenSSL so that neither side has a
// crypto dependency. It is a checksum against transfer corruption, not a
// security boundary, so no constant-time care is taken.
//
// This library depends on the C++ standard library only: the client links it
// and must never depend on the engine.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hxdem::common {

// Incremental hasher: Update() any number of times, then Final() (or
// FinalHex()) once. Not thread-safe; cheap to copy.
class Sha256 {
 public:
  using Digest = std::array<uint8_t, 32>;

  Sha256();

  void Update(const void* data, size_t size);
  void Update(std::string_view bytes) { Update(bytes.data(), bytes.size()); }

  // Pads, finishes and returns the digest of everything passed to Update.
  // REQUIRES: called at most once; the object is spent afterwards.
  Digest Final();

  // Final() as 64 lower-case hex characters. Same REQUIRES as Final().
  std::string FinalHex() { return ToHex(Final()); }

  // 64 lower-case hex characters.
  static std::string ToHex(const Digest& digest);

 private:
  void Compress(const uint8_t block[64]);

  std::array<uint32_t, 8> state_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;       // bytes waiting in buffer_
  uint64_t total_bytes_ = 0;  // message length so far [bytes]
};

// SHA-256 of a whole buffer, lower-case hex.
std::string Sha256Hex(std::string_view bytes);

}  // namespace hxdem::common
