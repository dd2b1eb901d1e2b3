// Authenticator: turns a call's "authorization: Bearer TOKEN" metadata into
// the Caller the service acts for.
//
// Open mode (an empty token set, e.g. no tokens file): every call is the
// anonymous admin "" (the single-user loopback set-up of scripts/main.sh).
// hxdemd refuses open mode on anything but a loopback address unless
// --insecure (see daemon_flags.h). With tokens, a call without a known token
// is UNAUTHENTICATED; the message says how to pass one but never which part
// was wrong.
//
// Thread safety: Identify may run on any gRPC thread while Replace (SIGHUP)
// swaps the set; the set is shared immutable data behind a mutex.
#pragma once

#include <memory>
#include <mutex>

#include <grpcpp/grpcpp.h>

#include "server/service/tokens.h"

namespace hxdem::server {

class Authenticator {
 public:
  explicit Authenticator(TokenSet tokens = TokenSet());

  // Installs a new set (hxdemd re-reads the tokens file on SIGHUP).
  void Replace(TokenSet tokens);
  bool open() const;

  // The caller of the call `context` belongs to, or UNAUTHENTICATED.
  grpc::Status Identify(const grpc::ServerContextBase& context, Caller* caller) const;

 private:
  std::shared_ptr<const TokenSet> Current() const;

  mutable std::mutex mu_;
  std::shared_ptr<const TokenSet> tokens_;
};

}  // namespace hxdem::server
