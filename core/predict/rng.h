#pragma once
// Random numbers for the Monte Carlo predictor. DESIGN section 2 wants every result to be a pure
// function of (inputs, seed, samples), never of the thread count or the scheduling, so no
// generator state is shared between paths: each path owns a generator whose starting state is a
// strong hash of its key (seed, sample index, path index, stream). Any path can be replayed on
// its own, on any thread, in any order.
//
// The per-path generator is xoshiro256++ (Blackman & Vigna 2019): four 64-bit words of state,
// about a nanosecond per draw, passes BigCrush, period 2^256 - 1. Hashing the key into the state
// (SplitMix64 finalizers, which are bijective) gives streams whose overlap is negligible even
// for 10^9 paths of 10^4 draws each, unlike a single-word keyed counter. A true counter-based
// generator (Philox4x32-10) costs 10-20 ns per four draws, as much as a whole collision of the
// walk, which draws 2-3 numbers per collision.
#include <cstdint>

namespace unscatter {

/// SplitMix64's finalizer: a bijective 64-bit mixer with full avalanche.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

/// Hash of a path's key; distinct keys give unrelated values.
constexpr std::uint64_t hash_key(std::uint64_t seed, std::uint64_t sample, std::uint64_t path,
                                 std::uint64_t stream) {
  // Each word enters through its own odd multiplier and a full mix, so (a, b) and (b, a) differ.
  std::uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ull);
  h = mix64(h ^ (sample * 0xd1b54a32d192ed03ull + 0x8cb92ba72f3d8dd7ull));
  h = mix64(h ^ (path * 0xaef17502108ef2d9ull + 0x2545f4914f6cdd1dull));
  h = mix64(h ^ (stream * 0xf1357aea2e62a9c5ull + 0x3c6ef372fe94f82bull));
  return h;
}

/// The generator of one Monte Carlo path, keyed by (seed, sample, path, stream).
class PathRng {
 public:
  /// The stream of the given key. `stream` separates independent walks of one path (e.g. the
  /// colour channel).
  constexpr PathRng(std::uint64_t seed, std::uint64_t sample, std::uint64_t path,
                    std::uint64_t stream = 0) {
    std::uint64_t x = hash_key(seed, sample, path, stream);
    // SplitMix64 expands the hash into the four state words (never all zero: mix64 is a
    // bijection, so at most one of four distinct inputs maps to zero).
    for (auto& word : s_) {
      x += 0x9e3779b97f4a7c15ull;
      word = mix64(x);
    }
  }

  /// The next 64 random bits.
  constexpr std::uint64_t next_u64() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// What next_u64() will return after `skip` more draws, without drawing (for prefetching
  /// what a coming draw will pick).
  constexpr std::uint64_t peek_u64(int skip = 0) const {
    PathRng ahead = *this;
    for (int i = 0; i < skip; ++i) ahead.next_u64();
    return ahead.next_u64();
  }

  /// Uniform in the open interval (0, 1), 53 bits: safe for log(u) and 1 / u.
  constexpr double uniform_open() { return (double(next_u64() >> 11) + 0.5) * 0x1.0p-53; }

  /// Uniform in [0, 1), 53 bits.
  constexpr double uniform() { return double(next_u64() >> 11) * 0x1.0p-53; }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace unscatter
