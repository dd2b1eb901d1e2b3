#include "server/runner/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hxdem::server {
namespace {

std::string OsError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

// fsync of an already written file, opened read-only (allowed on Linux and
// enough to flush the data written through other descriptors).
Status SyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return Status::Internal(OsError("cannot open for fsync", path));
  const int rc = ::fsync(fd);
  const std::string err = rc != 0 ? OsError("fsync failed on", path) : "";
  ::close(fd);
  if (rc != 0) return Status::Internal(err);
  return Status::Ok();
}

}  // namespace

std::string TempPathFor(const std::string& path) { return path + ".tmp"; }

Status CommitTempFile(const std::string& tmp_path, const std::string& final_path) {
  Status s = SyncPath(tmp_path, O_RDONLY);
  if (!s.ok()) {
    std::remove(tmp_path.c_str());
    return s;
  }
  if (std::rename(tmp_path.c_str(), final_path.c_str()) != 0) {
    const std::string err = OsError("cannot rename '" + tmp_path + "' to", final_path);
    std::remove(tmp_path.c_str());
    return Status::Internal(err + " (is the output directory writable?)");
  }
  const std::filesystem::path parent = std::filesystem::path(final_path).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  // The file is complete and in place; a failed directory sync only weakens
  // durability across a power cut, which the caller should still hear about.
  return SyncPath(dir, O_RDONLY | O_DIRECTORY);
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = TempPathFor(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return Status::Internal(OsError("cannot create", tmp) +
                            " (does the output directory exist and is it writable?)");
  }
  const size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool write_failed = written != contents.size();
  const std::string write_err = write_failed ? OsError("short write to", tmp) : "";
  if (std::fclose(f) != 0 || write_failed) {
    const std::string err = write_failed ? write_err : OsError("cannot close", tmp);
    std::remove(tmp.c_str());
    return Status::Internal(err + " (is the disk full?)");
  }
  return CommitTempFile(tmp, path);
}

}  // namespace hxdem::server
