/* SPDX-License-Identifier: MIT */
#pragma once
// Error reporting for the C++ core: setup and scene edits return a Status (or a
// Result<T>), never throw on expected bad input. The C ABI maps StatusCode one to one
// onto ct_status, so the numbering here is part of the contract.

#include <cstddef>
#include <string>
#include <utility>
#include <variant>

namespace cinetrack {

enum class StatusCode : int {
  Ok = 0,
  InvalidArgument = -1,
  NotFound = -2,
  OutOfMemory = -3,
  BackendUnavailable = -4,
  DeviceLost = -5,
  InvalidState = -6,
  Internal = -7,
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return {}; }

  bool isOk() const { return code_ == StatusCode::Ok; }
  explicit operator bool() const { return isOk(); }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::Ok;
  std::string message_;
};

inline Status invalidArgument(std::string message) {
  return {StatusCode::InvalidArgument, std::move(message)};
}
inline Status notFound(std::string message) { return {StatusCode::NotFound, std::move(message)}; }

// How much of an offending value a message quotes: enough to recognise it, never the
// megabytes a host may have passed.
constexpr size_t kQuotedValueLimit = 100;

// text itself when it is at most limit bytes long, else its first limit bytes followed by
// "..." and the whole length.
inline std::string abbreviated(const std::string& text, size_t limit = kQuotedValueLimit) {
  if (text.size() <= limit) return text;
  return text.substr(0, limit) + "... (" + std::to_string(text.size()) + " bytes)";
}

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : state_(std::move(status)) {}  // NOLINT(google-explicit-constructor)

  bool isOk() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return isOk(); }

  const T& value() const& { return std::get<T>(state_); }
  T& value() & { return std::get<T>(state_); }
  T&& value() && { return std::get<T>(std::move(state_)); }

  Status status() const { return isOk() ? Status::ok() : std::get<Status>(state_); }

 private:
  std::variant<T, Status> state_;
};

}  // namespace cinetrack
