// Tests of common/'s SHA-256 (shared by the server's DownloadArtifact checksum
// and the client's `hxdem fetch` verification). The one copy of these tests:
// it lives with the client tests because tests/ has no common/ folder.
#include "hxdem/common/sha256.h"

#include <gtest/gtest.h>

#include <string>

namespace hxdem::common {
namespace {

// FIPS 180-4 / NIST CSRC example vectors.
TEST(Sha256Test, EmptyString) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256Test, Abc) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256Test, TwoBlockMessage) {
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// One million 'a', fed in 997-byte pieces (prime, so never block-aligned) to
// exercise the buffering across many calls.
TEST(Sha256Test, MillionAsInUnevenPieces) {
  Sha256 hasher;
  const std::string piece(997, 'a');
  size_t fed = 0;
  for (; fed + piece.size() <= 1000000; fed += piece.size()) hasher.Update(piece);
  hasher.Update(std::string(1000000 - fed, 'a'));
  EXPECT_EQ(hasher.FinalHex(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Splitting the input at every possible point must not change the digest:
// this exercises the partial-block path of Update().
TEST(Sha256Test, IncrementalEqualsOneShot) {
  std::string msg;
  for (int i = 0; i < 200; ++i) msg.push_back(static_cast<char>(i * 7 + 3));
  const std::string expected = Sha256Hex(msg);
  for (size_t cut = 0; cut <= msg.size(); ++cut) {
    Sha256 hasher;
    hasher.Update(msg.data(), cut);
    hasher.Update(msg.data() + cut, msg.size() - cut);
    ASSERT_EQ(Sha256::ToHex(hasher.Final()), expected) << "cut at " << cut;
  }
}

// 55, 56 and 64 bytes straddle the padding boundary (the length field must
// fit after the 0x80 byte, or spill into another block).
TEST(Sha256Test, PaddingBoundaries) {
  EXPECT_EQ(Sha256Hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(Sha256Hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(Sha256Hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

}  // namespace
}  // namespace hxdem::common
