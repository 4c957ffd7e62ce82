/* SPDX-License-Identifier: MIT */
#pragma once
// A portable random generator (PCG32, XSH-RR variant). The standard library's engines
// are portable but its distributions are not: libstdc++, libc++ and MSVC turn the same
// engine output into different floats. Tracks must be identical for a seed on every
// platform and backend, so the project draws its own numbers.

#include <cstdint>

namespace cinetrack {

class Pcg32 {
 public:
  explicit Pcg32(uint64_t seed, uint64_t stream = 0x853c49e6748fea9bULL) {
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next();
    state_ += seed;
    next();
  }

  uint32_t next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }

  // Uniform in [0, 1) with 53 random bits, built from two draws: exact, no rounding
  // that could differ between compilers.
  double nextDouble() {
    const uint64_t hi = next() >> 5;  // 27 bits
    const uint64_t lo = next() >> 6;  // 26 bits
    return static_cast<double>((hi << 26) | lo) * (1.0 / 9007199254740992.0);
  }

  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * nextDouble(); }

 private:
  uint64_t state_ = 0;
  uint64_t inc_ = 0;
};

}  // namespace cinetrack
