// server/service/file_digest: the size and SHA-256 DownloadArtifact announces.
#include "server/service/file_digest.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hxdem/common/sha256.h"

namespace hxdem::server {
namespace {

TEST(FileDigestTest, MatchesTheInMemoryDigestOfTheSameBytes) {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("hxdem_file_digest_" + std::to_string(::getpid()) + ".bin");
  // Over one 64 KiB read, and not a multiple of it.
  std::string bytes;
  for (int i = 0; i < 70000; ++i) bytes.push_back(static_cast<char>((i * 31) & 0xff));
  {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  Result<FileDigest> digest = Sha256File(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(digest.ok()) << digest.status().message();
  EXPECT_EQ(digest->size, 70000);
  EXPECT_EQ(digest->sha256, common::Sha256Hex(bytes));
}

TEST(FileDigestTest, MissingFileIsNotFoundNamingThePath) {
  const std::string path = "/nonexistent/hxdem/results.h5";
  Result<FileDigest> digest = Sha256File(path);
  ASSERT_FALSE(digest.ok());
  EXPECT_EQ(digest.status().code(), Status::Code::kNotFound);
  EXPECT_NE(digest.status().message().find(path), std::string::npos) << digest.status().message();
}

}  // namespace
}  // namespace hxdem::server
