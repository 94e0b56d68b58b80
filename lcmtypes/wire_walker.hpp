// The walk that lcmtypes/lcm_registry.py generates for each type's well_formed(): over an encoded
// message field by field (big endian, after the 8-byte fingerprint), checking every declared length
// without allocating. lcm-gen 1.3.1's decoders trust the lengths: a large count makes them allocate
// gigabytes before they find the bytes missing, a negative one or a zero string length throws.
#pragma once

#include <cstdint>
#include <cstring>
#include <limits>

namespace detour::wire {

// a * b for element counts, saturating (a huge product is as malformed as a huge count).
constexpr int64_t times(int64_t a, int64_t b) {
  if (a < 0 || b < 0) return -1;
  if (b != 0 && a > std::numeric_limits<int64_t>::max() / b) return std::numeric_limits<int64_t>::max();
  return a * b;
}

class Walker {
 public:
  Walker(const uint8_t* data, int size) : d_(data), n_(size) {}
  void skip(int64_t bytes) {
    if (!ok_ || bytes < 0 || bytes > n_ - pos_) ok_ = false;
    else pos_ += bytes;
  }
  // A signed length field of `width` bytes (an array's element count); negative is malformed.
  int64_t length(int width) {
    if (!ok_ || n_ - pos_ < width) return fail();
    uint64_t u = 0;
    for (int i = 0; i < width; ++i) u = (u << 8) | d_[pos_ + i];
    pos_ += width;
    const int shift = 64 - 8 * width;
    const auto v = static_cast<int64_t>(u << shift) >> shift;  // sign-extend
    return v < 0 ? fail() : v;
  }
  // int32 length (the NUL included), the characters, the NUL: lcm's encoder writes strlen + 1 bytes,
  // so a NUL inside could not re-encode.
  void str() {
    const int64_t len = length(4);
    if (!ok_) return;
    if (len < 1 || len > n_ - pos_) return void(fail());
    const uint8_t* s = d_ + pos_;
    if (s[len - 1] != 0 || std::memchr(s, 0, static_cast<std::size_t>(len - 1)) != nullptr) return void(fail());
    pos_ += len;
  }
  void strs(int64_t k) {
    if (k < 0) return void(fail());
    for (int64_t i = 0; i < k && ok_; ++i) str();
  }
  // Every byte walked, none left over.
  bool done() const { return ok_ && pos_ == n_; }

 private:
  int64_t fail() {
    ok_ = false;
    return 0;
  }
  const uint8_t* d_;
  int64_t n_;
  int64_t pos_ = 8;
  bool ok_ = true;
};

}  // namespace detour::wire
