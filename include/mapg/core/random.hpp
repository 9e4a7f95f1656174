#pragma once
// Random number engine and the few distributions mapg uses, written out so that a seed gives the same
// numbers on every compiler and standard library (std:: distributions are implementation-defined).

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

namespace mapg {

/// xoshiro256++ (Blackman & Vigna), seeded through splitmix64. Small, fast, and a
/// std::uniform_random_bit_generator, so it also works with <random> where portability is not needed.
class Rng {
public:
  using result_type = std::uint64_t;

  explicit Rng(std::uint64_t seed = 0) { this->seed(seed); }

  void seed(std::uint64_t seed) {
    for (auto& word : state_) {
      seed += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      word = z ^ (z >> 31);
    }
  }

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }

  result_type operator()() {
    const std::uint64_t result = std::rotl(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = std::rotl(state_[3], 45);
    return result;
  }

  /// The four state words, to save an engine and continue its stream later (checkpoints).
  [[nodiscard]] std::array<std::uint64_t, 4> state() const noexcept { return {state_[0], state_[1], state_[2], state_[3]}; }
  void set_state(const std::array<std::uint64_t, 4>& words) noexcept {
    for (std::size_t i = 0; i < 4; ++i) state_[i] = words[i];
  }
  /// Whether `words` can be an engine's state: all zero is the one state xoshiro256++ never leaves (and never
  /// reaches from another), its stream zeros for ever.
  [[nodiscard]] static constexpr bool valid_state(const std::array<std::uint64_t, 4>& words) noexcept {
    return (words[0] | words[1] | words[2] | words[3]) != 0;
  }

  /// A new engine whose stream is independent of this one's (for a worker or an evaluation env).
  [[nodiscard]] Rng split() { return Rng((*this)()); }

  friend bool operator==(const Rng&, const Rng&) = default;

private:
  std::uint64_t state_[4]{};
};

/// Uniform on [0, 1) with the full mantissa of double.
template <std::uniform_random_bit_generator G>
double uniform01(G& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Uniform on [low, high).
template <std::uniform_random_bit_generator G>
double uniform(G& rng, double low, double high) {
  return low + (high - low) * uniform01(rng);
}

/// Uniform integer on [0, n), n > 0 (Lemire's multiply-shift; the bias is below 2^-32 for n < 2^32).
template <std::uniform_random_bit_generator G>
std::uint64_t uniform_index(G& rng, std::uint64_t n) {
  const std::uint64_t x = rng() >> 32;
  return (x * n) >> 32;
}

/// Standard normal N(0, 1) by the Box–Muller transform (one value per call, no hidden state).
template <std::uniform_random_bit_generator G>
double standard_normal(G& rng) {
  const double u1 = 1.0 - uniform01(rng);  // in (0, 1], so the log is finite
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace mapg
