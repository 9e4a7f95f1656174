// The settings descriptions (core/settings.hpp): text round trips, bound messages, dotted paths, and every
// configuration aggregate of the library walked field by field.
#include <mapg/mapg.hpp>
#include <mapg/core/settings.hpp>
#include <mapg/noise/gaussian.hpp>
#include <mapg/noise/ornstein_uhlenbeck.hpp>
#include <mapg/train/train_config.hpp>

#include <catch2/catch.hpp>

#include <limits>
#include <set>
#include <string>
#include <vector>

namespace {

struct Inner {
  double rate = 0.5;
  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    visit(mapg::Setting("rate", self.rate, "a rate").above(0).at_most(1));
  }
};

struct Outer {
  int count = 3;
  std::vector<mapg::Index> widths{64, 64};
  std::string name = "a";
  double limit = std::numeric_limits<double>::infinity();
  Inner inner{};
  template <class Self, class Visit>
  static void describe(Self& self, Visit&& visit) {
    static constexpr std::array<std::string_view, 2> names{"a", "b"};
    visit(mapg::Setting("count", self.count, "how many").at_least(1));
    visit(mapg::Setting("widths", self.widths, "hidden widths").not_empty().above(0));
    visit(mapg::Setting("name", self.name, "which one").one_of(names));
    visit(mapg::Setting("limit", self.limit, "an upper limit").infinite_allowed());
    visit(mapg::group("inner", self.inner, "the inner part"));
  }
};

std::vector<std::string> paths_of(const auto& config) {
  std::vector<std::string> paths;
  mapg::for_each_setting(config, [&](const std::string& path, const auto&) { paths.push_back(path); });
  return paths;
}

// Every setting of `config` is written as text and read back to the same value, and its default keeps its bounds.
template <class Config>
void round_trips_as_text(const Config& defaults) {
  Config copy = defaults;
  std::set<std::string> seen;
  mapg::for_each_setting(copy, [&](const std::string& path, const auto& setting) {
    INFO(path);
    CHECK(seen.insert(path).second);
    CHECK_FALSE(setting.doc().empty());
    CHECK_FALSE(setting.problem(setting.value()).has_value());
    using Value = typename std::remove_cvref_t<decltype(setting)>::Value;
    Value parsed{};
    REQUIRE(mapg::from_text(mapg::to_text(setting.value()), parsed));
    CHECK(parsed == setting.value());
  });
  CHECK_FALSE(seen.empty());
}

}  // namespace

TEST_CASE("settings are written as text and read back", "[settings]") {
  double x = 0;
  CHECK(mapg::to_text(0.001) == "0.001");
  CHECK(mapg::to_text(1e-8) == "1e-08");
  REQUIRE(mapg::from_text("0.1", x));
  CHECK(x == 0.1);
  CHECK(mapg::to_text(std::numeric_limits<double>::infinity()) == "inf");
  REQUIRE(mapg::from_text("-inf", x));
  CHECK(x == -std::numeric_limits<double>::infinity());
  CHECK_FALSE(mapg::from_text("0.1x", x));
  CHECK_FALSE(mapg::from_text("", x));
  CHECK(x == -std::numeric_limits<double>::infinity());  // unchanged by a refused text

  std::vector<mapg::Index> widths;
  REQUIRE(mapg::from_text("256,256", widths));
  CHECK(widths == std::vector<mapg::Index>{256, 256});
  CHECK_FALSE(mapg::from_text("256,", widths));
  std::array<mapg::Index, 2> pair{};
  CHECK_FALSE(mapg::from_text("1,2,3", pair));
  REQUIRE(mapg::from_text("3,4", pair));
  CHECK(pair == std::array<mapg::Index, 2>{3, 4});

  bool flag = false;
  CHECK_FALSE(mapg::from_text("yes", flag));
  REQUIRE(mapg::from_text("true", flag));
  CHECK(flag);

  mapg::CriticTarget target{};
  REQUIRE(mapg::from_text("sampled_head", target));
  CHECK(target == mapg::CriticTarget::sampled_head);
  CHECK_FALSE(mapg::from_text("mean", target));
  CHECK(mapg::text_kind<mapg::CriticTarget>() == "one of mean_over_heads, sampled_head");
}

TEST_CASE("a description gives dotted paths and bound messages", "[settings]") {
  Outer config;
  CHECK(paths_of(config) == std::vector<std::string>{"count", "widths", "name", "limit", "inner.rate"});
  CHECK_NOTHROW(mapg::check_settings(config, "Outer"));

  config.inner.rate = 1.5;
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"), "mapg: Outer.inner.rate: must be in (0, 1] (got 1.5)");
  config.inner.rate = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"),
                    "mapg: Outer.inner.rate: must be a number, not NaN (got nan)");
  config.inner.rate = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"),
                    "mapg: Outer.inner.rate: must be in (0, 1] and finite (got inf)");
  config = Outer{};
  config.widths = {64, 0};
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"),
                    "mapg: Outer.widths: must not be empty; each entry must be > 0 (got 64,0)");
  config.widths.clear();
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"), Catch::StartsWith("mapg: Outer.widths: must not be empty"));
  config = Outer{};
  config.name = "c";
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"), "mapg: Outer.name: must be one of a, b (got c)");
  config = Outer{};
  config.count = 0;
  CHECK_THROWS_WITH(mapg::check_settings(config, "Outer"), "mapg: Outer.count: must be >= 1 (got 0)");

  int only = 2;
  const auto exactly_one = mapg::Setting("only", only, "exactly one").at_least(1).at_most(1);
  CHECK(exactly_one.requirement() == "must be 1");
  CHECK(exactly_one.problem(2) == "must be 1");
  CHECK_FALSE(exactly_one.problem(1).has_value());
}

TEST_CASE("every library config describes each field once, and its defaults keep their bounds", "[settings]") {
  round_trips_as_text(mapg::MapgConfig{});
  round_trips_as_text(mapg::Td3Config{});
  round_trips_as_text(mapg::Svg0Config{});
  round_trips_as_text(mapg::A3cConfig{});
  round_trips_as_text(mapg::AdamConfig{});
  round_trips_as_text(mapg::TrainConfig{});
  round_trips_as_text(mapg::OrnsteinUhlenbeckConfig{});
  round_trips_as_text(mapg::GaussianNoiseConfig{});
  round_trips_as_text(mapg::PendulumConfig{});

  // TD3 and SVG(0) extend MAPG's settings at the same level, with their own after them.
  const auto td3 = paths_of(mapg::Td3Config{});
  CHECK(td3.front() == "heads");
  CHECK(td3.back() == "policy_delay");
  CHECK(std::find(td3.begin(), td3.end(), "adam.beta1") != td3.end());
}

TEST_CASE("validate names the field through the description", "[settings]") {
  CHECK_THROWS_WITH(mapg::MapgConfig{.tau = 1.5}.validate(), "mapg: MapgConfig.tau: must be in (0, 1] (got 1.5)");
  CHECK_THROWS_WITH((mapg::MapgConfig{.adam = {.beta2 = 1.0}}.validate()),
                    "mapg: MapgConfig.adam.beta2: must be in [0, 1) (got 1)");
  mapg::Td3Config td3;
  td3.actor_critic.batch_size = 0;
  CHECK_THROWS_WITH(td3.validate(), Catch::StartsWith("mapg: Td3Config.batch_size: must be > 0"));
  CHECK_THROWS_WITH((mapg::MapgConfig{.batch_size = 128, .replay_capacity = 100}.validate()),
                    Catch::Contains("MapgConfig.replay_capacity: must hold at least one batch"));
  CHECK_THROWS_WITH((mapg::MapgConfig{.critic_hidden = {64}}.validate()),
                    "mapg: MapgConfig.critic_action_layer: must name one of the 1 hidden layers of critic_hidden, "
                    "0 to 0 (got 1)");
  CHECK_THROWS_WITH((mapg::MapgConfig{.critic_hidden = {}}.validate()),
                    Catch::StartsWith("mapg: MapgConfig.critic_hidden: "));
  CHECK_NOTHROW((mapg::MapgConfig{.critic_hidden = {64}, .critic_action_layer = 0}.validate()));
  CHECK_THROWS_WITH((mapg::A3cConfig{.initial_sigma = 0.01, .sigma_floor = 0.01}.validate()),
                    Catch::Contains("A3cConfig.initial_sigma: must be above sigma_floor"));
  CHECK_THROWS_WITH((mapg::OrnsteinUhlenbeckConfig{.theta = 1.0, .dt = 2.0}.validate()),
                    Catch::Contains("theta * dt must be < 2"));
}
