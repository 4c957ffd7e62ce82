/* SPDX-License-Identifier: MIT */
#pragma once
// Random numbers for the scenes, written here rather than taken from <random>: the
// standard distributions are implemented differently by libstdc++, libc++ and MSVC, and
// the dynamic scene must move the same way for every camera system on every platform.
// PCG32 (O'Neill, pcg-random.org: XSH-RR output over a 64-bit LCG), seeded through
// splitmix64.

#include <cstdint>

namespace ctsamples {

// splitmix64's finaliser: mixes an integer into a well spread 64-bit value.
inline uint64_t mixBits(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class SampleRandom {
 public:
  // Distinct streams of one seed are independent sequences: each dynamic object draws
  // from its own, so adding an object does not change how the others move.
  SampleRandom(uint64_t seed, uint64_t stream) {
    increment_ = (mixBits(stream) << 1u) | 1u;
    state_ = 0;
    next32();
    state_ += mixBits(seed);
    next32();
  }

  uint32_t next32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + increment_;
    const uint32_t xorShifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rotation = static_cast<uint32_t>(old >> 59u);
    return (xorShifted >> rotation) | (xorShifted << ((32u - rotation) & 31u));
  }

  // Uniform in [0, 1) with 53 random bits, the whole precision of a double.
  double uniform() {
    const uint64_t high = next32();
    const uint64_t low = next32();
    const uint64_t bits = ((high << 32u) | low) >> 11u;
    return static_cast<double>(bits) * (1.0 / 9007199254740992.0);
  }

  // Uniform in [low, high) (just low when they are equal).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }

 private:
  uint64_t state_;
  uint64_t increment_;
};

}  // namespace ctsamples
