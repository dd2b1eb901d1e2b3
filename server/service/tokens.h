// Bearer tokens: who may call hxdemd, and as whom.
//
// A token is "hxd_" + 64 hex digits (256 bits from the kernel's RNG), shown
// once by `hxdemd token add NAME --role user|admin` and never stored. The
// tokens file keeps, per token, one line
//
//   NAME ROLE SALT SHA256
//
// where SALT is 16 random bytes (hex) and SHA256 = SHA-256(SALT bytes ||
// token), hex. A plain salted hash (common/'s SHA-256), not a slow KDF: a
// KDF exists to make guessing a low-entropy password expensive, and a
// 256-bit random token cannot be guessed at any hash rate; the salt makes
// equal tokens in two files (or a precomputed table) useless. Comparison is
// constant-time over the digest. Lines starting with '#' and blank lines are
// ignored.
//
// Thread safety: a TokenSet is immutable after Parse; Authenticate may be
// called from any number of threads.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hxdem/common/status.h"

namespace hxdem::server {

enum class Role { kUser, kAdmin };

// "user" / "admin".
const char* RoleName(Role role);
std::optional<Role> ParseRole(std::string_view name);

// Who is calling. `admin` sees every job; a user only the jobs whose owner
// is `name`.
struct Caller {
  std::string name;
  bool admin = false;
};

struct TokenEntry {
  std::string name;  // [A-Za-z0-9._-]{1,64}
  Role role = Role::kUser;
  std::string salt_hex;    // 32 hex digits
  std::string digest_hex;  // 64 hex digits
};

class TokenSet {
 public:
  // Parses the text of a tokens file. kInvalidArgument naming the line for a
  // malformed one, or for a name given twice.
  static Result<TokenSet> Parse(const std::string& text, const std::string& path);
  // Reads and parses `path`; a missing file is an empty set.
  static Result<TokenSet> Load(const std::string& path);

  bool empty() const { return entries_.empty(); }
  const std::vector<TokenEntry>& entries() const { return entries_; }

  // The caller holding `token`, or nullopt for a token no entry matches.
  std::optional<Caller> Authenticate(std::string_view token) const;

  // A new random token for `name` and the entry that recognises it.
  // kInvalidArgument for a bad name or one already present.
  Result<std::pair<std::string, TokenEntry>> NewToken(const std::string& name, Role role) const;

  // The file text: a comment header, then one line per entry.
  std::string Format() const;

  void Add(TokenEntry entry) { entries_.push_back(std::move(entry)); }
  // Removes the entry named `name`; false if there is none.
  bool Remove(const std::string& name);

 private:
  std::vector<TokenEntry> entries_;
};

// The token of an "authorization: Bearer TOKEN" metadata value; nullopt for
// any other form.
std::optional<std::string_view> BearerToken(std::string_view authorization);

}  // namespace hxdem::server
