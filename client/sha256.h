// SHA-256 (FIPS 180-4), used by `hxdem fetch` to verify downloaded artifacts.
//
// Written here rather than taken from OpenSSL so that the client has no
// crypto dependency; it only checks integrity, it is not a security boundary.
// Incremental: feed any number of Update() calls, then Final() once.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace hxdem::cli {

class Sha256 {
 public:
  using Digest = std::array<uint8_t, 32>;

  Sha256();

  void Update(const void* data, size_t size);
  void Update(std::string_view s) { Update(s.data(), s.size()); }

  // Pads, finishes and returns the digest. REQUIRES: called at most once; the
  // object must not be updated afterwards.
  Digest Final();

  // Lower-case hex, 64 characters.
  static std::string ToHex(const Digest& d);

  // Convenience: the hex digest of a whole buffer.
  static std::string HexOf(std::string_view s);

 private:
  void Compress(const uint8_t block[64]);

  std::array<uint32_t, 8> state_;
  std::array<uint8_t, 64> buffer_{};
  size_t buffered_ = 0;       // bytes in buffer_
  uint64_t total_bytes_ = 0;  // message length so far
};

}  // namespace hxdem::cli
