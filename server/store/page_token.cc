#include "server/store/page_token.h"

#include <algorithm>
#include <charconv>
#include <string_view>
#include <system_error>
#include <vector>

namespace hxdem::server {
namespace {

constexpr std::string_view kTokenVersion = "p1";

// 64-bit FNV-1a: a fingerprint, not security; a forged token can only page
// through jobs the caller may list anyway.
class Fnv1a {
 public:
  void Add(std::string_view bytes) {
    // Length first, so ("ab","c") and ("a","bc") differ.
    AddRaw(std::to_string(bytes.size()));
    AddRaw(":");
    AddRaw(bytes);
  }
  uint64_t hash() const { return hash_; }

 private:
  void AddRaw(std::string_view bytes) {
    for (unsigned char c : bytes) {
      hash_ ^= c;
      hash_ *= 0x100000001b3ULL;
    }
  }
  uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::string HexEncode(std::string_view bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(bytes.size() * 2);
  for (unsigned char c : bytes) {
    out.push_back(kDigits[c >> 4]);
    out.push_back(kDigits[c & 0xf]);
  }
  return out;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool HexDecode(std::string_view hex, std::string* out) {
  if (hex.size() % 2 != 0) return false;
  out->clear();
  for (size_t i = 0; i < hex.size(); i += 2) {
    int hi = HexValue(hex[i]), lo = HexValue(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out->push_back(static_cast<char>(hi * 16 + lo));
  }
  return true;
}

std::vector<std::string_view> Split(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  for (size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == sep) {
      parts.push_back(text.substr(start, i - start));
      start = i + 1;
    }
  }
  return parts;
}

// Parses all of `text` as a number in `base`; false on any other character.
template <typename T>
bool ParseWhole(std::string_view text, int base, T* value) {
  if (text.empty()) return false;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value, base);
  return ec == std::errc() && end == text.data() + text.size();
}

Status BadToken(const std::string& token, std::string_view why) {
  std::string shown = token.size() > 64 ? token.substr(0, 64) + "..." : token;
  return Status::InvalidArgument("page_token \"" + shown + "\" " + std::string(why) +
                                 "; pass the next_page_token of the previous page of the same "
                                 "query unchanged, or an empty token for the first page");
}

}  // namespace

uint64_t FilterFingerprint(const ListFilter& filter) {
  Fnv1a h;
  h.Add(filter.state ? JobStateName(*filter.state) : "*");
  // A token from one user's listing must not page through another's.
  h.Add(filter.owner ? "owner:" + *filter.owner : "*");
  for (const auto& [key, value] : filter.labels) {  // std::map: a fixed order
    h.Add(key);
    h.Add(value);
  }
  return h.hash();
}

uint64_t FilterFingerprint(const GroupListFilter& filter) {
  Fnv1a h;
  h.Add("groups");  // a job listing's token is no group listing's
  h.Add(filter.owner ? "owner:" + *filter.owner : "*");
  return h.hash();
}

std::string EncodePageToken(const PageCursor& cursor, uint64_t filter_fingerprint) {
  char fingerprint[17];
  auto res = std::to_chars(fingerprint, fingerprint + sizeof(fingerprint), filter_fingerprint, 16);
  std::string plain = std::string(kTokenVersion) + "|" + std::string(fingerprint, res.ptr) + "|" +
                      std::to_string(cursor.created_ms) + "|" + std::to_string(cursor.seq);
  return HexEncode(plain);
}

Result<PageCursor> DecodePageToken(const std::string& token, uint64_t filter_fingerprint) {
  std::string plain;
  if (!HexDecode(token, &plain)) return BadToken(token, "is not a token this server issued");
  std::vector<std::string_view> parts = Split(plain, '|');
  uint64_t fingerprint = 0;
  PageCursor cursor;
  if (parts.size() != 4 || parts[0] != kTokenVersion || !ParseWhole(parts[1], 16, &fingerprint) ||
      !ParseWhole(parts[2], 10, &cursor.created_ms) || !ParseWhole(parts[3], 10, &cursor.seq)) {
    return BadToken(token, "is not a token this server issued");
  }
  if (fingerprint != filter_fingerprint) {
    return BadToken(token, "was issued for a different state or label filter");
  }
  return cursor;
}

Result<PageRequest> ResolvePageRequest(int32_t page_size, const std::string& page_token,
                                       uint64_t filter_fingerprint) {
  if (page_size < 0) {
    return Status::InvalidArgument("page_size is " + std::to_string(page_size) + "; use 0 for the default (" +
                                   std::to_string(JobStore::kDefaultPageSize) +
                                   ") or a positive count up to " + std::to_string(JobStore::kMaxPageSize));
  }
  PageRequest request;
  request.page_size =
      page_size == 0 ? JobStore::kDefaultPageSize : std::min<int32_t>(page_size, JobStore::kMaxPageSize);
  if (!page_token.empty()) {
    Result<PageCursor> cursor = DecodePageToken(page_token, filter_fingerprint);
    if (!cursor.ok()) return cursor.status();
    request.after = cursor.value();
  }
  return request;
}

}  // namespace hxdem::server
