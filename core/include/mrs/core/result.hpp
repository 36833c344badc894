#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace mrs::core {

/// An expected outcome that did not happen, as a value: no plan, an unreachable pose, a timed-out
/// request. Broken invariants abort instead; bad input files are reported as diagnostics.
struct Error {
  std::string message;

  friend bool operator==(const Error&, const Error&) = default;
};

/// Tag to build a failed `Result` from an error: `return Failure{Error{"..."}};`.
template <typename E>
struct Failure {
  E error;
};
template <typename E>
Failure(E) -> Failure<E>;

/// Either a value or an error, like C++23 `std::expected` (which libstdc++ 12 does not have).
template <typename T, typename E = Error>
class [[nodiscard]] Result {
 public:
  using value_type = T;
  using error_type = E;

  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit by design
  template <typename G>
  Result(Failure<G> f) : v_(std::in_place_index<1>, std::move(f.error)) {}  // NOLINT

  [[nodiscard]] bool has_value() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }

  [[nodiscard]] T& value() & {
    assert(has_value());
    return std::get<0>(v_);
  }
  [[nodiscard]] const T& value() const& {
    assert(has_value());
    return std::get<0>(v_);
  }
  [[nodiscard]] T&& value() && {
    assert(has_value());
    return std::get<0>(std::move(v_));
  }
  [[nodiscard]] const E& error() const& {
    assert(!has_value());
    return std::get<1>(v_);
  }
  [[nodiscard]] E&& error() && {
    assert(!has_value());
    return std::get<1>(std::move(v_));
  }

  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, E> v_;
};

/// The result of an operation that yields nothing but may fail.
using Status = Result<std::monostate>;

[[nodiscard]] inline Status ok() { return Status{std::monostate{}}; }

}  // namespace mrs::core
