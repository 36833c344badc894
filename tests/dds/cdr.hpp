#pragma once

// A reader of XCDR1 little-endian bytes (the CDR_LE encapsulation, then the stream), written
// from the OMG CDR rules ROS 2's middleware follows: each primitive aligned to its size from
// the stream's start, a string as its length with the NUL then the bytes, a sequence as its
// count then the elements. The tests decode MRS's messages with it, from the ROS 2 definitions,
// not from the generated code.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace mrs::testing {

class CdrReader {
 public:
  explicit CdrReader(std::vector<std::uint8_t> b) : b_(std::move(b)) {
    if (b_.size() < 4 || b_[0] != 0x00 || b_[1] != 0x01) throw std::runtime_error("not CDR_LE");
  }
  std::uint32_t u32() { return little<std::uint32_t>(4); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() {
    const auto bits = little<std::uint64_t>(8);
    double v = 0;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  std::vector<std::uint8_t> octets(std::size_t n) {
    need(n);
    std::vector<std::uint8_t> out(b_.begin() + static_cast<std::ptrdiff_t>(at_),
                                  b_.begin() + static_cast<std::ptrdiff_t>(at_ + n));
    at_ += n;
    return out;
  }
  std::string string() {
    const std::uint32_t n = u32();  // with its NUL
    auto o = octets(n);
    if (n == 0 || o.back() != 0) throw std::runtime_error("a string without its NUL");
    return {o.begin(), o.end() - 1};
  }
  std::vector<double> f64s() {
    std::vector<double> out(u32());
    for (auto& v : out) v = f64();
    return out;
  }
  std::vector<std::string> strings() {
    std::vector<std::string> out(u32());
    for (auto& s : out) s = string();
    return out;
  }
  [[nodiscard]] bool at_end() const { return at_ == b_.size(); }

 private:
  template <typename T>
  T little(std::size_t n) {
    align(n);
    need(n);
    T v = 0;
    for (std::size_t k = n; k-- > 0;) v = static_cast<T>((v << 8) | b_[at_ + k]);
    at_ += n;
    return v;
  }
  // Alignment counts from the stream's start, after the 4-byte encapsulation.
  void align(std::size_t n) { at_ = 4 + (at_ - 4 + n - 1) / n * n; }
  void need(std::size_t n) const {
    if (at_ + n > b_.size()) throw std::runtime_error("the bytes end early");
  }
  std::vector<std::uint8_t> b_;
  std::size_t at_ = 4;
};

}  // namespace mrs::testing
