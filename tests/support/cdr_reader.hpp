#pragma once

// Reads ROS 2 messages from their CDR bytes by hand (XCDR1, little endian, as ROS 2 sends
// them): the 4-byte CDR_LE encapsulation, then each primitive aligned to its size from the
// start of the stream, a string as its length with the NUL and the bytes, a sequence as its
// count and the elements. For tests that check what MRS writes against the published ROS 2
// definitions, not against the code idlc generated.

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mrs::testing {

class CdrReader {
 public:
  explicit CdrReader(std::vector<std::uint8_t> b) : b_(std::move(b)) {
    if (b_.size() < 4 || b_[0] != 0x00 || b_[1] != 0x01) throw std::runtime_error("not CDR_LE");
  }
  std::uint8_t u8() {
    need(1);
    return b_[at_++];
  }
  bool boolean() { return u8() != 0; }
  std::uint32_t u32() { return fixed<std::uint32_t>(); }
  std::int32_t i32() { return fixed<std::int32_t>(); }
  float f32() { return fixed<float>(); }
  double f64() { return fixed<double>(); }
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
  /// A sequence of float64 (its count, then the values).
  std::vector<double> f64s() {
    std::vector<double> out(u32());
    for (auto& v : out) v = f64();
    return out;
  }
  /// A sequence of strings.
  std::vector<std::string> strings() {
    std::vector<std::string> out(u32());
    for (auto& s : out) s = string();
    return out;
  }
  [[nodiscard]] bool at_end() const { return at_ == b_.size(); }

 private:
  template <typename T>
  T fixed() {
    align(sizeof(T));
    need(sizeof(T));
    T v{};
    std::memcpy(&v, b_.data() + at_, sizeof(T));  // the machine is little endian, as CDR_LE
    at_ += sizeof(T);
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
