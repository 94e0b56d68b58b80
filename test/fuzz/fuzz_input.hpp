// Turns fuzz bytes into values within a declared range (and back, for the seed maker), so that the
// binary targets spend their time on values the config loader would accept, edges included.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace detour::fuzz {

// Reads past the end as zeros, so every input is a complete (if dull) case.
class ByteReader {
 public:
  ByteReader(const uint8_t* data, std::size_t size) : p_(data), n_(size) {}
  uint8_t u8() { return i_ < n_ ? p_[i_++] : 0; }
  uint16_t u16() { return static_cast<uint16_t>(u8() | (u8() << 8)); }
  uint32_t u32() { return static_cast<uint32_t>(u16()) | (static_cast<uint32_t>(u16()) << 16); }
  double raw_double() {
    uint64_t bits = static_cast<uint64_t>(u32()) | (static_cast<uint64_t>(u32()) << 32);
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  // A value in [lo, hi]: spread evenly, or just above lo / just below hi (1e-k of the span), or raw
  // bits clamped into the range. Mode byte, then 2, 1, 1 or 8 bytes.
  double in(double lo, double hi) {
    double v = lo;
    switch (u8() % 4) {
      case 0: v = lo + (hi - lo) * (u16() / 65535.0); break;
      case 1: v = lo + (hi - lo) * std::pow(10.0, -static_cast<double>(u8() % 40)); break;
      case 2: v = hi - (hi - lo) * std::pow(10.0, -static_cast<double>(u8() % 40)); break;
      default: {
        double d = raw_double();
        v = std::isnan(d) ? lo : std::fmin(hi, std::fmax(lo, d));
      }
    }
    return std::fmin(hi, std::fmax(lo, v));
  }
  int in_int(int lo, int hi) {
    return lo + static_cast<int>(u32() % (static_cast<uint64_t>(hi) - static_cast<uint64_t>(lo) + 1));
  }
  // Any finite coordinate: small integers, [-1000, 1000], scaled to 1e12, or raw bits.
  double coordinate() {
    switch (u8() % 4) {
      case 0: return static_cast<int8_t>(u8());
      case 1: return -1000.0 + 2000.0 * (u16() / 65535.0);
      case 2: return (static_cast<int16_t>(u16()) / 32768.0) * std::pow(10.0, u8() % 13);
      default: {
        double d = raw_double();
        return std::isfinite(d) ? d : 0.0;
      }
    }
  }
  bool done() const { return i_ >= n_; }

 private:
  const uint8_t* p_;
  std::size_t n_;
  std::size_t i_ = 0;
};

// The inverse for seeds: writes what ByteReader reads back as (about) the given value.
class ByteWriter {
 public:
  void u8(uint8_t v) { out.push_back(v); }
  void u16(uint16_t v) { u8(v & 0xff), u8(v >> 8); }
  void u32(uint32_t v) { u16(v & 0xffff), u16(static_cast<uint16_t>(v >> 16)); }
  void in(double lo, double hi, double v) {
    u8(0);
    u16(static_cast<uint16_t>(std::lround(65535.0 * (v - lo) / (hi - lo))));
  }
  void in_int(int lo, int v) { u32(static_cast<uint32_t>(v - lo)); }
  void coordinate(double v) {  // within [-1000, 1000]
    u8(1);
    u16(static_cast<uint16_t>(std::lround(65535.0 * (v + 1000.0) / 2000.0)));
  }
  std::vector<uint8_t> out;
};

}  // namespace detour::fuzz
