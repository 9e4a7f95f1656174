// The code of docs/guide.md §9 ("Write your own Env"), examples/guide/point_mass.hpp: it compiles, the adapters
// give it the Env contract, and an agent trains on it. (The check `docs.guide_env` keeps the guide's copy equal.)

#include "guide/point_mass.hpp"

#include <catch2/catch.hpp>

#include <cmath>

TEST_CASE("the guide's own env is a checked, time-limited mapg::Env", "[env][guide]") {
  using Env = guide::PointMass<double>;
  STATIC_REQUIRE(mapg::Env<guide::PointMassCore<double>>);
  STATIC_REQUIRE(mapg::Env<Env>);
  Env env(std::in_place, guide::PointMassCore<double>{}, 100);
  mapg::Rng rng(1);
  const mapg::Vector<double> push = mapg::Vector<double>::Zero(2);
  CHECK_THROWS_WITH(env.step(push), Catch::Contains("point_mass: step 1: step() called before reset()"));
  const mapg::Vector<double> start = env.reset(rng);
  CHECK(start.size() == 4);
  CHECK(start.tail(2).isZero());
  CHECK_THROWS_WITH(env.step(mapg::Vector<double>::Constant(2, std::nan(""))),
                    Catch::Contains("point_mass: step 1: action[0] is not finite"));
  int steps = 1;
  while (!env.step(push).done()) ++steps;  // at rest it never leaves the arena
  CHECK(steps == 100);
  CHECK_THROWS_WITH(env.step(push), Catch::Contains("ended at step 100"));
}

TEST_CASE("an agent trains on the guide's own env as on a shipped one", "[env][guide][agent]") {
  const mapg::Evaluation evaluation = guide::train_point_mass(2000, 1);
  CHECK(evaluation.episodes() == 10);
  CHECK(std::isfinite(evaluation.mean));
  for (const int length : evaluation.lengths) CHECK((length >= 1 && length <= 100));
}
