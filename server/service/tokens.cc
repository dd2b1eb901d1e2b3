#include "server/service/tokens.h"

#include <sys/random.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hxdem/common/sha256.h"

namespace hxdem::server {
namespace {

constexpr std::string_view kTokenPrefix = "hxd_";
constexpr size_t kTokenBytes = 32;
constexpr size_t kSaltBytes = 16;

std::string Hex(const uint8_t* bytes, size_t n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (size_t i = 0; i < n; ++i) {
    out.push_back(kDigits[bytes[i] >> 4]);
    out.push_back(kDigits[bytes[i] & 15]);
  }
  return out;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool IsHex(std::string_view s, size_t digits) {
  if (s.size() != digits) return false;
  for (char c : s) {
    if (HexValue(c) < 0) return false;
  }
  return true;
}

std::string Unhex(std::string_view s) {
  std::string out;
  for (size_t i = 0; i + 1 < s.size(); i += 2) {
    out.push_back(static_cast<char>(HexValue(s[i]) * 16 + HexValue(s[i + 1])));
  }
  return out;
}

bool RandomBytes(uint8_t* out, size_t n) {
  size_t got = 0;
  while (got < n) {
    const ssize_t r = getrandom(out + got, n - got, 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    got += static_cast<size_t>(r);
  }
  return true;
}

bool ValidName(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string DigestHex(std::string_view salt_hex, std::string_view token) {
  common::Sha256 h;
  h.Update(Unhex(salt_hex));
  h.Update(token);
  return h.FinalHex();
}

// Equal-length comparison whose time does not depend on where the strings
// differ.
bool ConstantTimeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

const char* RoleName(Role role) { return role == Role::kAdmin ? "admin" : "user"; }

std::optional<Role> ParseRole(std::string_view name) {
  if (name == "user") return Role::kUser;
  if (name == "admin") return Role::kAdmin;
  return std::nullopt;
}

Result<TokenSet> TokenSet::Parse(const std::string& text, const std::string& path) {
  TokenSet set;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    TokenEntry e;
    std::string role, extra;
    fields >> e.name >> role >> e.salt_hex >> e.digest_hex;
    const std::string where = path + ":" + std::to_string(number);
    if (e.name.empty() && role.empty()) continue;  // whitespace only
    std::optional<Role> parsed = ParseRole(role);
    if (!ValidName(e.name) || !parsed || !IsHex(e.salt_hex, 2 * kSaltBytes) ||
        !IsHex(e.digest_hex, 64) || (fields >> extra)) {
      return Status::InvalidArgument(
          where + ": not a token line (NAME user|admin SALT SHA256); re-create the token with "
                  "`hxdemd token add NAME --role user|admin` and delete this line");
    }
    e.role = *parsed;
    for (const TokenEntry& other : set.entries_) {
      if (other.name == e.name) {
        return Status::InvalidArgument(where + ": token name " + e.name +
                                       " is given twice; keep one line per name");
      }
    }
    set.entries_.push_back(std::move(e));
  }
  return set;
}

Result<TokenSet> TokenSet::Load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (errno == ENOENT) return TokenSet();
    return Status::Internal("cannot read the tokens file " + path + ": " + std::strerror(errno) +
                            "; check its permissions or choose another with --tokens");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
}

std::optional<Caller> TokenSet::Authenticate(std::string_view token) const {
  if (token.size() != kTokenPrefix.size() + 2 * kTokenBytes ||
      token.substr(0, kTokenPrefix.size()) != kTokenPrefix) {
    return std::nullopt;
  }
  std::optional<Caller> found;
  // Every entry is hashed, matched or not, so the time taken does not tell
  // which entry (if any) matched.
  for (const TokenEntry& e : entries_) {
    if (ConstantTimeEqual(DigestHex(e.salt_hex, token), e.digest_hex) && !found) {
      found = Caller{e.name, e.role == Role::kAdmin};
    }
  }
  return found;
}

Result<std::pair<std::string, TokenEntry>> TokenSet::NewToken(const std::string& name,
                                                              Role role) const {
  if (!ValidName(name)) {
    return Status::InvalidArgument("token name \"" + name +
                                   "\" is not 1 to 64 of the characters A-Z a-z 0-9 . _ -");
  }
  for (const TokenEntry& e : entries_) {
    if (e.name == name) {
      return Status::AlreadyExists("a token named " + name +
                                   " exists; remove it first (`hxdemd token remove " + name +
                                   "`) or choose another name");
    }
  }
  uint8_t secret[kTokenBytes];
  uint8_t salt[kSaltBytes];
  if (!RandomBytes(secret, sizeof secret) || !RandomBytes(salt, sizeof salt)) {
    return Status::Internal(std::string("the kernel's random generator failed: ") +
                            std::strerror(errno));
  }
  std::string token = std::string(kTokenPrefix) + Hex(secret, sizeof secret);
  TokenEntry entry{name, role, Hex(salt, sizeof salt), ""};
  entry.digest_hex = DigestHex(entry.salt_hex, token);
  return std::make_pair(std::move(token), std::move(entry));
}

std::string TokenSet::Format() const {
  std::string text =
      "# hxdemd tokens: NAME ROLE SALT SHA256(SALT || token). Written by `hxdemd token add`;\n"
      "# the tokens themselves are not stored. Delete a line to revoke (then SIGHUP hxdemd).\n";
  for (const TokenEntry& e : entries_) {
    text += e.name + " " + RoleName(e.role) + " " + e.salt_hex + " " + e.digest_hex + "\n";
  }
  return text;
}

bool TokenSet::Remove(const std::string& name) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->name == name) {
      entries_.erase(it);
      return true;
    }
  }
  return false;
}

std::optional<std::string_view> BearerToken(std::string_view authorization) {
  constexpr std::string_view kBearer = "Bearer ";
  if (authorization.size() <= kBearer.size() || authorization.substr(0, kBearer.size()) != kBearer) {
    return std::nullopt;
  }
  return authorization.substr(kBearer.size());
}

}  // namespace hxdem::server
