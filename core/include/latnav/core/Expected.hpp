#pragma once
//! Expected<T>: the result of loading or configuring something: a value, or an Error that says
//! what went wrong (file, line or key, expected and actual). GCC 12 has no std::expected.
//!
//!   Expected<MotionPrimitiveSet> set = readMprim("pr2.mprim");
//!   if (!set) { std::cerr << set.error().message << "\n"; return 2; }
//!   use(*set);
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace latnav::core {

//! What kind of failure an Error is, for callers that act on it (the CLI's exit codes) without
//! reading the message. Most errors are bad input.
enum class ErrorKind { InvalidInput, StartInCollision, GoalInCollision, NoPath };

//! A human-readable error. `message` is complete: it names where and what.
struct Error {
  std::string message;
  ErrorKind kind = ErrorKind::InvalidInput;
};

//! The one exception type latnav throws at its API boundary (e.g. Expected::value() on error).
class LatnavError : public std::runtime_error {
 public:
  explicit LatnavError(const std::string& message) : std::runtime_error(message) {}
};

template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}  // NOLINT
  Expected(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  bool hasValue() const { return storage_.index() == 0; }
  explicit operator bool() const { return hasValue(); }

  //! Throws LatnavError with the error message when there is no value.
  T& value() & {
    throwIfError();
    return std::get<0>(storage_);
  }
  const T& value() const& {
    throwIfError();
    return std::get<0>(storage_);
  }
  T&& value() && {
    throwIfError();
    return std::get<0>(std::move(storage_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { return std::get<1>(storage_); }

 private:
  void throwIfError() const {
    if (storage_.index() != 0) throw LatnavError(std::get<1>(storage_).message);
  }
  std::variant<T, Error> storage_;
};

//! For operations that return nothing on success.
struct Ok {};
using Status = Expected<Ok>;

inline Error makeError(std::string message, ErrorKind kind = ErrorKind::InvalidInput) {
  return Error{std::move(message), kind};
}
//! `e` with context in front of its message, its kind kept: `return prefixed("ground truth: ", e);`
inline Error prefixed(const std::string& context, const Error& e) { return Error{context + e.message, e.kind}; }

}  // namespace latnav::core
