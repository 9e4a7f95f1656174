// The guide's registry entries (docs/guide.md §11): an env and an agent of one's own go through train's whole
// program, its flags, its checks and its records, as the shipped ones do.
#include "guide/gaussian_mapg_entry.hpp"
#include "guide/point_mass_entry.hpp"
#include "train/train_main.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace {

int run_train(std::vector<std::string> args, const mapg::examples::RunChoice& choice, auto entry_pair) {
  args.insert(args.begin(), "train");
  std::vector<char*> argv;
  for (auto& arg : args) argv.push_back(arg.data());
  using Pair = decltype(entry_pair);
  mapg::examples::AloneRank alone;
  return mapg::examples::detail::train_main<typename Pair::first_type, typename Pair::second_type>(
      static_cast<int>(argv.size()), argv.data(), choice, alone);
}

}  // namespace

TEST_CASE("an env and an agent of one's own are trained and recorded by train", "[programs]") {
  const auto dir = std::filesystem::temp_directory_path() / "mapg-registry-entries";
  std::filesystem::remove_all(dir);
  mapg::examples::RunChoice choice;
  choice.env = choice.env_text = "point_mass";
  choice.agent = "mapg-gaussian";
  const std::vector<std::string> args{"--env.max_episode_steps", "50", "--noise.sigma=0.3", "--steps", "600",
                                      "--warmup", "100", "--heads", "2", "--eval-episodes", "2", "--quiet",
                                      "--no-plot", "--out", dir.string()};
  const int status = run_train(args, choice, std::pair<guide::PointMassEntry, guide::GaussianMapgEntry>{});
  REQUIRE(status == 0);
  const auto config = mapg::examples::load_json(dir / "config.json");
  CHECK(config["env"]["name"] == "point_mass");
  CHECK(config["env"]["max_episode_steps"] == 50);
  CHECK(config["agent"]["name"] == "mapg-gaussian");
  CHECK(config["noise"] == mapg::examples::Json::parse(R"({"type": "gaussian", "sigma": 0.3})"));
  CHECK(std::filesystem::exists(dir / "summary.json"));
  std::filesystem::remove_all(dir);
}
