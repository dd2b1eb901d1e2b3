// Status and Result<T>: the one error style of hxdem (engine, case library,
// runner, store, service, client) for errors a user can act on.
//
// Modelled on LevelDB's Status and Jolt's Result: cheap when OK, a named kind
// plus a message that says what is wrong and how to fix it otherwise. Nothing
// throws across an API or exits the process. In common/ (standard library
// only) so that the store and the client need not reach into the engine.
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace hxdem {

class [[nodiscard]] Status {
 public:
  enum class Code { kOk, kInvalidArgument, kNotFound, kAlreadyExists, kFailedPrecondition, kCancelled,
                    kInternal };

  Status() = default;
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string msg) { return {Code::kInvalidArgument, std::move(msg)}; }
  static Status NotFound(std::string msg) { return {Code::kNotFound, std::move(msg)}; }
  static Status AlreadyExists(std::string msg) { return {Code::kAlreadyExists, std::move(msg)}; }
  static Status FailedPrecondition(std::string msg) { return {Code::kFailedPrecondition, std::move(msg)}; }
  static Status Cancelled(std::string msg) { return {Code::kCancelled, std::move(msg)}; }
  static Status Internal(std::string msg) { return {Code::kInternal, std::move(msg)}; }

  bool ok() const { return code_ == Code::kOk; }
  Code code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  Status(Code c, std::string m) : code_(c), message_(std::move(m)) {}
  Code code_ = Code::kOk;
  std::string message_;
};

// A value, or the error that explains why there is none. The error is a
// Status by default; where one call reports several problems at once the
// error is their list (the case library's parsers: Result<Case,
// std::vector<Violation>>), and the CLI's carries its exit code
// (Result<T, CliError>). Result<void, E> is success or an error, no value.
template <typename T, typename E = Status>
class [[nodiscard]] Result {
 public:
  // From anything a T is made of (a T, or e.g. one alternative of a variant T).
  template <typename U = T>
    requires(std::is_constructible_v<T, U &&> && !std::is_same_v<std::remove_cvref_t<U>, Result> &&
             !std::is_same_v<std::remove_cvref_t<U>, E>)
  Result(U&& value) : value_(std::forward<U>(value)) {}  // NOLINT: implicit by design
  Result(E error) : error_(std::move(error)) {}  // NOLINT
  bool ok() const { return value_.has_value(); }
  // The error; a default E (for Status: OK) when ok().
  const E& error() const { return error_; }
  const E& status() const
    requires std::is_same_v<E, Status>
  {
    return error_;
  }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }

 private:
  std::optional<T> value_;
  E error_;
};

template <typename E>
class [[nodiscard]] Result<void, E> {
 public:
  Result() = default;  // success
  Result(E error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  bool ok() const { return !error_.has_value(); }
  // REQUIRES: !ok().
  const E& error() const { return *error_; }

 private:
  std::optional<E> error_;
};

}  // namespace hxdem
