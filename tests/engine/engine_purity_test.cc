// The engine's dependency rule (STYLE.md: "engine knows nothing of gRPC,
// SQLite, HDF5 or files"): no file under engine/ includes an RPC, database or
// file-format header, or does file I/O. The scan runs over the source tree at
// HXDEM_SOURCE_DIR (set by CMake to this checkout).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#ifndef HXDEM_SOURCE_DIR
#error "HXDEM_SOURCE_DIR must name the repository root (see tests/engine/CMakeLists.txt)"
#endif

namespace {

namespace fs = std::filesystem;

// Include paths the engine must not use: gRPC, protobuf, SQLite, HDF5.
const std::regex kForbiddenInclude(
    R"(^\s*#\s*include\s*[<"](grpc|grpcpp|google/protobuf|sqlite3|hdf5|H5)[^>"]*[>"])");
// File I/O: C stdio opening files, C++ file streams.
const std::regex kFileIo(R"(\b(fopen|freopen|ifstream|ofstream|fstream)\b)");

// Removes // and /* */ comments, and with `strip_strings` also the contents
// of string and character literals, keeping the line structure. Includes are
// checked with strings kept (their paths sit in quotes); file I/O with strings
// stripped, so a comment or message that names the rule ("no ifstream here")
// is not a violation.
std::string Strip(const std::string& src, bool strip_strings) {
  std::string out;
  out.reserve(src.size());
  enum { kCode, kLine, kBlock, kString, kChar } state = kCode;
  for (size_t i = 0; i < src.size(); ++i) {
    const char c = src[i];
    const char next = i + 1 < src.size() ? src[i + 1] : '\0';
    switch (state) {
      case kCode:
        if (c == '/' && next == '/') {
          state = kLine;
          ++i;
          continue;
        }
        if (c == '/' && next == '*') {
          state = kBlock;
          ++i;
          continue;
        }
        if (strip_strings && c == '"') state = kString;
        if (strip_strings && c == '\'') state = kChar;
        out += c;
        break;
      case kLine:
        if (c == '\n') {
          state = kCode;
          out += c;
        }
        break;
      case kBlock:
        if (c == '*' && next == '/') {
          state = kCode;
          ++i;
        } else if (c == '\n') {
          out += c;
        }
        break;
      case kString:
      case kChar:
        if (c == '\\') {
          ++i;
        } else if ((state == kString && c == '"') || (state == kChar && c == '\'') || c == '\n') {
          state = kCode;  // closed (or unterminated at the line end: resync)
          out += c;
        }
        break;
    }
  }
  return out;
}

// Returns one line per violation: "<file>:<line>: <what>: <source line>".
std::vector<std::string> Violations(const std::string& name, const std::string& src) {
  std::vector<std::string> found;
  auto scan = [&](const std::string& text, const std::regex& re, const char* what) {
    std::istringstream in(text);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (std::regex_search(line, re)) {
        found.push_back(name + ":" + std::to_string(n) + ": " + what + ": " + line);
      }
    }
  };
  scan(Strip(src, false), kForbiddenInclude, "forbidden include");
  scan(Strip(src, true), kFileIo, "file I/O");
  return found;
}

bool IsCppSource(const fs::path& p) {
  const std::string ext = p.extension().string();
  return ext == ".h" || ext == ".hpp" || ext == ".cc" || ext == ".cpp" || ext == ".cxx" || ext == ".inc";
}

TEST(EnginePurityTest, EngineHasNoRpcDatabaseFileFormatOrFileIo) {
  const fs::path engine = fs::path(HXDEM_SOURCE_DIR) / "engine";
  ASSERT_TRUE(fs::is_directory(engine)) << engine << " not found: is HXDEM_SOURCE_DIR right?";
  std::vector<std::string> all;
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(engine)) {
    if (!entry.is_regular_file() || !IsCppSource(entry.path())) continue;
    std::ifstream in(entry.path());
    std::stringstream buf;
    buf << in.rdbuf();
    ++files;
    for (std::string& v : Violations(fs::relative(entry.path(), HXDEM_SOURCE_DIR).string(), buf.str())) {
      all.push_back(std::move(v));
    }
  }
  EXPECT_GE(files, 5) << "suspiciously few engine sources found under " << engine;
  std::string report;
  for (const std::string& v : all) report += v + "\n";
  EXPECT_TRUE(all.empty()) << "the engine must stay pure C++ (move I/O to server/ or the runner):\n"
                           << report;
}

// The scanner itself: it must catch what it is meant to catch.
TEST(EnginePurityTest, ScannerFlagsForbiddenIncludes) {
  for (const char* src : {"#include <grpcpp/grpcpp.h>\n", "#include \"google/protobuf/message.h\"\n",
                          "#include <sqlite3.h>\n", "#include <hdf5.h>\n", "#include \"H5Cpp.h\"\n",
                          "  #  include <grpc/grpc.h>\n"}) {
    EXPECT_EQ(Violations("x.cc", src).size(), 1u) << src;
  }
}

TEST(EnginePurityTest, ScannerFlagsFileIo) {
  for (const char* src : {"FILE* f = fopen(path, \"r\");\n", "std::ifstream in(p);\n",
                          "std::ofstream out(p);\n", "std::fstream io;\n"}) {
    EXPECT_EQ(Violations("x.cc", src).size(), 1u) << src;
  }
}

TEST(EnginePurityTest, ScannerIgnoresCommentsStringsAndLookalikes) {
  for (const char* src : {"// no fopen or ifstream here\n", "/* #include <sqlite3.h> */\n",
                          "const char* k = \"ofstream\";\n", "int my_fopen_count = 0;\n",
                          "#include <vector>\n", "#include \"hxdem/study.h\"\n"}) {
    EXPECT_TRUE(Violations("x.cc", src).empty()) << src;
  }
}

}  // namespace
