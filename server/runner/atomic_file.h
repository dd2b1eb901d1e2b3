// Crash-safe file replacement: write a sibling "<path>.tmp", flush it to the
// disk, then rename it over <path>. A reader (or a job restarted after a
// crash) sees either the old complete file or the new complete file, never a
// torn one.
#pragma once

#include <string>

#include "hxdem/common/status.h"

namespace hxdem::server {

// The temporary name a writer uses for `path` before the final rename.
std::string TempPathFor(const std::string& path);

// Makes the finished, closed file `tmp_path` durable (fsync) and renames it
// to `final_path`, then fsyncs the directory so the rename itself survives a
// power cut. On failure `tmp_path` is removed and the message names the step
// and the OS error.
// REQUIRES: tmp_path and final_path are on the same file system (siblings).
Status CommitTempFile(const std::string& tmp_path, const std::string& final_path);

// Writes `contents` to `path` atomically via TempPathFor(path).
Status WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace hxdem::server
