#pragma once

#include <memory>
#include <type_traits>
#include <utility>

namespace mrs::actors::detail {

template <typename Signature>
class UniqueFunction;

/// A move-only `std::function` (C++23's `std::move_only_function`, which libstdc++ 12 only has
/// under -std=c++23): reply callbacks and timer actions may capture move-only state.
template <typename R, typename... Args>
class UniqueFunction<R(Args...)> {
 public:
  UniqueFunction() = default;
  // Implicit, as std::function's; the constraint keeps it from hiding the move constructor.
  // NOLINTBEGIN(google-explicit-constructor,bugprone-forwarding-reference-overload)
  template <typename F>
  requires(!std::is_same_v<std::decay_t<F>, UniqueFunction> &&
           std::is_invocable_r_v<R, std::decay_t<F>&, Args...>) UniqueFunction(F&& f)
      : impl_(std::make_unique<Model<std::decay_t<F>>>(std::forward<F>(f))) {}
  // NOLINTEND(google-explicit-constructor,bugprone-forwarding-reference-overload)

  UniqueFunction(UniqueFunction&&) noexcept = default;
  UniqueFunction& operator=(UniqueFunction&&) noexcept = default;
  UniqueFunction(const UniqueFunction&) = delete;
  UniqueFunction& operator=(const UniqueFunction&) = delete;
  ~UniqueFunction() = default;

  explicit operator bool() const noexcept { return impl_ != nullptr; }
  R operator()(Args... args) { return impl_->call(std::forward<Args>(args)...); }

 private:
  struct Concept {
    virtual ~Concept() = default;
    virtual R call(Args... args) = 0;
  };
  template <typename F>
  struct Model final : Concept {
    explicit Model(F&& f) : fn(std::move(f)) {}
    explicit Model(const F& f) : fn(f) {}
    R call(Args... args) override { return fn(std::forward<Args>(args)...); }
    F fn;
  };
  std::unique_ptr<Concept> impl_;
};

}  // namespace mrs::actors::detail
