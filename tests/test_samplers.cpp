// Tests of the head samplers: uniform frequencies, greedy argmax with ties, the fixed head and the errors.

#include "mapg/samplers/fixed_head.hpp"
#include "mapg/samplers/greedy_head.hpp"
#include "mapg/samplers/uniform_head.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace {

using mapg::FixedHead;
using mapg::GreedyHead;
using mapg::Rng;
using mapg::UniformHead;
using Catch::Matchers::Contains;

constexpr std::span<const double> no_q{};

}  // namespace

TEST_CASE("The samplers model mapg::Sampler and say whether they need Q values", "[sampler]") {
  STATIC_REQUIRE(mapg::Sampler<UniformHead>);
  STATIC_REQUIRE(mapg::Sampler<GreedyHead>);
  STATIC_REQUIRE(mapg::Sampler<FixedHead>);
  STATIC_REQUIRE_FALSE(UniformHead::needs_q_values);
  STATIC_REQUIRE(GreedyHead::needs_q_values);
  STATIC_REQUIRE_FALSE(FixedHead::needs_q_values);
}

TEST_CASE("UniformHead picks every head with equal frequency", "[sampler]") {
  const int heads = GENERATE(2, 3, 10);
  CAPTURE(heads);
  UniformHead sampler;
  Rng rng(31);
  const int n = 100000;
  std::vector<int> counts(static_cast<std::size_t>(heads), 0);
  for (int i = 0; i < n; ++i) {
    const int j = sampler.select(heads, no_q, rng);
    REQUIRE(j >= 0);
    REQUIRE(j < heads);
    ++counts[static_cast<std::size_t>(j)];
  }
  // Pearson's statistic is ~χ²(k = heads − 1) under uniformity. Laurent & Massart's bound
  // P(χ²_k >= k + 2√(kx) + 2x) <= e^−x with x = 14 puts a false failure below 1e-6, while a head that is
  // never drawn (or drawn 10% too often) pushes the statistic far past it at this n.
  const double expected = static_cast<double>(n) / heads;
  double chi2 = 0;
  for (const int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  const double k = heads - 1;
  const double x = 14;
  CAPTURE(chi2);
  CHECK(chi2 < k + 2 * std::sqrt(k * x) + 2 * x);
}

TEST_CASE("UniformHead follows the engine and ignores Q values", "[sampler]") {
  UniformHead sampler;
  Rng a(5), b(5);
  const std::array<double, 4> q{100.0, -1.0, 3.0, 2.0};
  for (int i = 0; i < 200; ++i) REQUIRE(sampler.select(4, no_q, a) == sampler.select(4, q, b));
  CHECK(sampler.select(1, no_q, a) == 0);
  REQUIRE_THROWS_WITH(sampler.select(0, no_q, a), Contains("UniformHead") && Contains("got 0"));
}

TEST_CASE("GreedyHead picks the argmax of Q, the lowest index on ties", "[sampler]") {
  GreedyHead sampler;
  Rng rng(1);
  const Rng before = rng;
  const std::array<double, 5> q{-3.0, 2.5, -1.0, 7.0, 6.9};
  CHECK(sampler.select(5, q, rng) == 3);
  const std::array<double, 4> all_negative{-5.0, -0.5, -2.0, -0.6};
  CHECK(sampler.select(4, all_negative, rng) == 1);
  const std::array<double, 4> tie{1.0, 4.0, 2.0, 4.0};
  CHECK(sampler.select(4, tie, rng) == 1);
  const std::array<double, 3> flat{0.25, 0.25, 0.25};
  CHECK(sampler.select(3, flat, rng) == 0);
  const std::array<double, 3> last{0.0, 0.0, 1e-12};
  CHECK(sampler.select(3, last, rng) == 2);
  const std::array<double, 1> one{-1.0};
  CHECK(sampler.select(1, one, rng) == 0);
  CHECK(rng == before);  // greedy choice draws nothing
}

TEST_CASE("GreedyHead rejects a Q vector of the wrong size or with a NaN", "[sampler]") {
  GreedyHead sampler;
  Rng rng(2);
  const std::array<double, 3> q{1.0, 2.0, 3.0};
  REQUIRE_THROWS_WITH(sampler.select(4, q, rng), Contains("GreedyHead") && Contains("3 values for 4 heads"));
  REQUIRE_THROWS_WITH(sampler.select(2, q, rng), Contains("3 values for 2 heads"));
  REQUIRE_THROWS_WITH(sampler.select(3, no_q, rng), Contains("0 values for 3 heads"));
  const std::array<double, 3> bad{1.0, std::numeric_limits<double>::quiet_NaN(), 3.0};
  REQUIRE_THROWS_WITH(sampler.select(3, bad, rng), Contains("head 1") && Contains("not finite"));
}

TEST_CASE("FixedHead always picks its head", "[sampler]") {
  Rng rng(3);
  const Rng before = rng;
  CHECK(FixedHead{}.select(1, no_q, rng) == 0);
  const FixedHead third{.head = 2};
  for (int i = 0; i < 10; ++i) REQUIRE(third.select(5, no_q, rng) == 2);
  CHECK(third.select(3, no_q, rng) == 2);
  CHECK(rng == before);
}

TEST_CASE("FixedHead names the head and the head count when the head does not exist", "[sampler]") {
  Rng rng(4);
  REQUIRE_THROWS_AS(FixedHead{.head = 3}.select(3, no_q, rng), mapg::Error);
  REQUIRE_THROWS_WITH(FixedHead{.head = 3}.select(3, no_q, rng),
                      Contains("FixedHead.head") && Contains("head 3") && Contains("M = 3"));
  REQUIRE_THROWS_WITH(FixedHead{.head = 10}.select(1, no_q, rng), Contains("head 10") && Contains("M = 1"));
  REQUIRE_THROWS_WITH(FixedHead{.head = -1}.select(4, no_q, rng), Contains("head -1") && Contains("M = 4"));
  REQUIRE_THROWS_WITH(FixedHead{}.select(0, no_q, rng), Contains("FixedHead") && Contains("got 0"));
}
