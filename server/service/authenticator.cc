#include "server/service/authenticator.h"

#include <string_view>
#include <utility>

namespace hxdem::server {

Authenticator::Authenticator(TokenSet tokens)
    : tokens_(std::make_shared<const TokenSet>(std::move(tokens))) {}

void Authenticator::Replace(TokenSet tokens) {
  auto next = std::make_shared<const TokenSet>(std::move(tokens));
  std::lock_guard<std::mutex> lock(mu_);
  tokens_ = std::move(next);
}

std::shared_ptr<const TokenSet> Authenticator::Current() const {
  std::lock_guard<std::mutex> lock(mu_);
  return tokens_;
}

bool Authenticator::open() const { return Current()->empty(); }

grpc::Status Authenticator::Identify(const grpc::ServerContextBase& context, Caller* caller) const {
  const std::shared_ptr<const TokenSet> tokens = Current();
  if (tokens->empty()) {
    *caller = Caller{"", true};
    return grpc::Status::OK;
  }
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "this server needs a token: pass --token TOKEN or set HXDEM_TOKEN (an operator "
            "creates one with `hxdemd token add NAME --role user`)"};
  }
  const std::string_view value(it->second.data(), it->second.size());
  const std::optional<std::string_view> token = BearerToken(value);
  std::optional<Caller> who = token ? tokens->Authenticate(*token) : std::nullopt;
  if (!who) {
    return {grpc::StatusCode::UNAUTHENTICATED,
            "the token is not valid on this server (mistyped, revoked, or from another "
            "server): ask its operator for a new one"};
  }
  *caller = std::move(*who);
  return grpc::Status::OK;
}

}  // namespace hxdem::server
