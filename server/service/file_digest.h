// The size and SHA-256 of a result file, for the checksum DownloadArtifact
// announces in its first chunk. The hash itself is hxdem_common's (shared with
// the client, which verifies it).
#pragma once

#include <cstdint>
#include <string>

#include "hxdem/common/status.h"

namespace hxdem::server {

struct FileDigest {
  int64_t size = 0;    // [bytes]
  std::string sha256;  // lower-case hex
};

// Streams the file at `path` through SHA-256. kNotFound if it cannot be
// opened, kInternal on a read error; both messages name the path.
Result<FileDigest> Sha256File(const std::string& path);

}  // namespace hxdem::server
