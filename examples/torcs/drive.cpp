// drive: runs a driver on a TORCS-style track and writes what it did — a per-step CSV and a top-down
// SVG/PNG of the driven line coloured by speed. The driver is the rule-based ScriptedDriver, or an agent
// (DDPG, or MAPG with 10 heads) that `drive` first trains with mapg::train and evaluates with
// mapg::evaluate on the training and a validation track: the thesis's driving check (§5.3.2), whose
// metric is the distance raced per episode. With --scr the scripted driver drives over the SCR protocol.
// --video FILE.mp4 and --frames DIR film the episodes driven from the start line from above (torcs/film.hpp).
// Every setting of the env, the SCR client and the scripted driver is a flag (`--env.car.mass 1200`), made from
// the settings' descriptions, as is the table `--list-settings` prints.
//
//   drive --track oval --out runs/oval                       # the scripted driver, one lap-long episode
//   drive --driver mapg --track ridge --validation canyon --steps 100000 --out runs/mapg
//   drive --scr 127.0.0.1:3001                                # against torcs_server or a real TORCS
//   drive --track ridge --video ridge.mp4                     # the scripted driver's lap, filmed
//   drive --env.random_start true --env.stuck_speed 2 --scripted.max_speed 60

#include "common/command_line.hpp"
#include "common/frame_sink.hpp"
#include "common/parse_flags.hpp"
#include "common/settings_cli.hpp"
#include "common/settings_table.hpp"
#include "mapg/mapg.hpp"
#include "torcs/film.hpp"
#include "torcs/picture.hpp"
#include "torcs/scr_client_env.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace mapg::torcs;
using mapg::examples::GivenSettings;

struct Options {
  std::string validation = "canyon";
  std::string driver = "scripted";
  bool scr = false;  // drive over SCR (--scr HOST:PORT or any --scr.* setting)
  std::string out = "drive-out";
  std::string video;   // the episodes from the start line as H.264 (one per track for a trained driver), or none
  std::string frames;  // ... as PNG frames, or none
  std::int64_t steps = 100000;
  std::int64_t warmup = 1000;
  int eval_episodes = 100;
  std::uint64_t seed = 1;
  TorcsSettings env{.track = "oval"};
  ScrClientConfig client{};
  ScriptedDriverConfig scripted{};
  GivenSettings given;  // the settings' paths the command line set

  [[nodiscard]] bool gave(const std::string& path) const { return given.contains(path); }
};

// The flags of drive; `o` receives the values.
void add_flags(CLI::App& app, Options& o, bool& list_settings) {
  using mapg::examples::add_count_option;
  // An empty path (an unset shell variable) is refused: it would silently mean "none".
  const auto non_empty = [](const std::string& text) {
    return text.empty() ? std::string("needs a non-empty path") : std::string();
  };
  app.add_option("--driver", o.driver, "scripted, ddpg or mapg (trained first, then evaluated)")
      ->check(CLI::IsMember({"scripted", "ddpg", "mapg"}))
      ->capture_default_str();
  app.add_option("--validation", o.validation, "for a trained driver: the validation track (name or .trk file)")
      ->capture_default_str();
  add_count_option(app, "--steps", o.steps, "for a trained driver: training steps", 1);
  add_count_option(app, "--warmup", o.warmup, "for a trained driver: steps of random actions first", 0);
  add_count_option(app, "--eval-episodes", o.eval_episodes, "for a trained driver: evaluation episodes per track", 1);
  app.add_option("--seed", o.seed, "seed of every random draw")->capture_default_str();
  app.add_option("--out", o.out, "directory of the CSV files and pictures")->capture_default_str();
  app.add_option("--video", o.video,
                 "film the episode from the start line from above, as H.264 through ffmpeg at 1/control_period "
                 "frames per second (a trained driver: one per track, FILE-<track>.mp4)")
      ->type_name("FILE.mp4")->check(non_empty);
  app.add_option("--frames", o.frames,
                 "film the episode from the start line to DIR/frame-NNNNN.png (a trained driver: DIR/<track>/)")
      ->type_name("DIR")->check(non_empty);
  app.add_option_function<std::string>(
         "--scr",
         [&o](const std::string& address) {
           const auto colon = address.rfind(':');
           std::uint16_t port = 0;
           if (colon == std::string::npos || colon == 0 || !mapg::from_text(address.substr(colon + 1), port) ||
               port == 0) {
             throw CLI::ValidationError("--scr", "expects HOST:PORT, got '" + address + "'");
           }
           o.client.host = address.substr(0, colon);
           o.client.port = port;
           o.scr = true;
         },
         "drive the scripted driver over SCR against the server at HOST:PORT (the --scr.* settings)")
      ->type_name("HOST:PORT");
  app.add_flag("--list-settings", list_settings, "print the settings as Markdown tables and exit");
  mapg::examples::add_setting_flags(app, o.env, "env.", "Env settings",
                                    {{"env.track", "--track"},
                                     {"env.max_episode_steps", "--episode-steps"},
                                     {"env.brake_action_low", "--brake-low"},
                                     {"env.control_period", "--control-period"}},
                                    &o.given);
  mapg::examples::add_setting_flags(app, o.client, "scr.", "SCR client settings (with --scr)", {}, &o.given);
  mapg::examples::add_setting_flags(app, o.scripted, "scripted.", "Scripted driver settings", {}, &o.given);
}

void list_settings(const Options& o) {
  std::printf("Env settings (the flag is --NAME)\n\n%s\n", mapg::examples::settings_table(o.env, "env.").c_str());
  std::printf("SCR client settings\n\n%s\n", mapg::examples::settings_table(o.client, "scr.").c_str());
  std::printf("Scripted driver settings\n\n%s", mapg::examples::settings_table(o.scripted, "scripted.").c_str());
}

// The env's settings for a run, with random starts on or off (the pictures' episodes start at the line).
TorcsEnvConfig env_config(const Options& o, bool random_start) {
  TorcsEnvConfig c = o.env.config;
  c.random_start = random_start;
  return c;
}

// The scripted driver for sensors set to `track_angles` on `car`, unless its own settings say otherwise.
ScriptedDriver scripted_driver(const Options& o, const std::array<double, 19>& track_angles, const CarParams& car) {
  ScriptedDriverConfig c = o.scripted;
  if (!o.gave("scripted.track_angles")) c.track_angles = track_angles;
  if (!o.gave("scripted.steer_lock")) c.steer_lock = car.steer_lock;
  return ScriptedDriver(c, car);
}

// Per-step record of one episode, kept for the CSV and the picture.
struct Trace {
  std::string csv = "step,time_s,x_m,y_m,speed_kmh,steer,accel,brake,gear,rpm,track_pos,angle_rad,dist_raced_m,reward\n";
  std::vector<LinePoint> line;

  void add(int step, const Simulation& sim, const Sensors& s, double steer, double accel, double brake, double reward) {
    const auto& st = sim.car().state();
    char row[320];
    std::snprintf(row, sizeof row, "%d,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.4f,%d,%.1f,%.4f,%.5f,%.3f,%.5f\n", step,
                  sim.time(), st.x, st.y, sim.speed() * 3.6, steer, accel, brake, s.gear, s.rpm, s.track_pos, s.angle,
                  s.dist_raced, reward);
    csv += row;
    line.push_back({st.x, st.y, sim.speed() * 3.6});
  }
};

// Where an episode's film goes: nowhere, or a video and/or frames' directory.
struct FilmPaths {
  std::filesystem::path video, frames;
  [[nodiscard]] bool empty() const { return video.empty() && frames.empty(); }
};

// The film paths of the episode on `track` when a driver drives several tracks: FILE-<track>.mp4 and DIR/<track>.
FilmPaths film_paths(const Options& o, const std::string& track) {
  FilmPaths paths;
  if (!o.video.empty()) {
    std::filesystem::path video = o.video;
    const std::string extension = video.extension().string();
    video.replace_extension();
    video += "-" + track + (extension.empty() ? std::string(".mp4") : extension);
    paths.video = video;
  }
  if (!o.frames.empty()) paths.frames = std::filesystem::path(o.frames) / track;
  return paths;
}

// Drives one episode from the start line with `policy(observation, sensors) -> action` and writes
// <stem>.csv/.svg/.png, and the film of every step if `film` names one. Returns the episode's summary.
template <class Policy>
EpisodeSummary drive_episode(TorcsEnv<float>& env, Policy&& policy, const std::filesystem::path& stem,
                             const std::string& title, mapg::Rng& rng, const FilmPaths& film = {}) {
  Trace trace;
  std::optional<RaceFilm> camera;
  std::optional<mapg::examples::FrameSink> sink;
  if (!film.empty()) {
    camera.emplace(env.simulation().track(), env.simulation().car().params());
    sink.emplace(film.frames, film.video, camera->width(), camera->height(), 1.0 / env.config().rules.control_period);
  }
  double episode_return = 0.0;
  const auto shoot = [&](int step) {
    if (!camera) return;
    const Simulation& sim = env.simulation();
    char caption[160];
    std::snprintf(caption, sizeof caption, "%s  step %d  return %.1f\n", title.c_str(), step, episode_return);
    sink->add(camera->draw(sim.car().state(), sim.speed() * 3.6, caption + car_caption(sim)));
  };
  auto obs = env.reset(rng);
  trace.add(0, env.simulation(), env.sensors(), 0, 0, 0, 0);
  shoot(0);
  for (;;) {
    const mapg::Vector<float> action = policy(obs, env.sensors());
    auto r = env.step(action);
    episode_return += static_cast<double>(r.reward);
    trace.add(env.episode_step(), env.simulation(), env.sensors(), action[0], action[1], std::max(0.0f, action[2]),
              r.reward);
    shoot(env.episode_step());
    if (r.done()) break;
    obs = std::move(r.observation);
  }
  if (sink) sink->finish();
  auto csv = stem;
  csv += ".csv";
  mapg::write_file_atomically(csv, trace.csv, "drive");
  write_track_pictures(stem, env.simulation().track(), trace.line, title);
  if (!film.video.empty()) std::printf("wrote %s (%d frames)\n", film.video.string().c_str(), sink->count());
  if (!film.frames.empty()) std::printf("wrote %s/frame-*.png (%d)\n", film.frames.string().c_str(), sink->count());
  return env.episode_log().back();
}

void print_summary(const char* what, const EpisodeSummary& e, double control_period) {
  std::printf("%s: %.1f m raced in %d steps (%.1f s), %d laps, ended: %s\n", what, e.distance_raced, e.steps,
              e.steps * control_period, e.laps, std::string(to_string(e.reason)).c_str());
}

// The env's action for a control: [steer, accel, brake].
mapg::Vector<float> action_of(const CarControl& c) {
  mapg::Vector<float> a(3);
  a << static_cast<float>(c.steer), static_cast<float>(c.accel), static_cast<float>(c.brake);
  return a;
}

int run_scripted(const Options& o) {
  mapg::examples::create_directory_of("--out", o.out);
  const bool random_start = o.gave("env.random_start") && o.env.config.random_start;
  TorcsEnv<float> env(load_track(o.env.track, shipped_track_dir()), env_config(o, random_start));
  const ScriptedDriver driver = scripted_driver(o, env.config().simulation.track_angles, env.config().car);
  mapg::Rng rng(o.seed);
  double top = 0.0;
  const auto e = drive_episode(
      env,
      [&](const mapg::Vector<float>&, const Sensors& s) {
        top = std::max(top, s.speed_x);
        return action_of(driver.drive(s));
      },
      std::filesystem::path(o.out) / "drive", "scripted driver", rng, {o.video, o.frames});
  print_summary("scripted driver", e, env.config().rules.control_period);
  std::printf("top speed %.1f km/h; last lap %.2f s\n", top, env.sensors().last_lap_time);
  std::printf("wrote %s/drive.csv, drive.svg, drive.png\n", o.out.c_str());
  return 0;
}

// The scripted driver over SCR. The env's time limit (--episode-steps) holds here too unless --scr.max_episode_steps
// is given.
int run_scr(const Options& o) {
  ScrClientConfig config = o.client;
  if (!o.gave("scr.max_episode_steps")) config.rules.max_episode_steps = o.env.config.rules.max_episode_steps;
  ScrClientEnv<float> env(config);
  const ScriptedDriver driver = scripted_driver(o, config.track_angles, config.car);
  mapg::Rng rng(o.seed);
  env.reset(rng);
  for (;;) {
    if (env.step(action_of(driver.drive(env.sensors()))).done()) break;
  }
  env.close();
  print_summary("scripted driver over SCR", env.episode_log().back(), config.control_period());
  return 0;
}

std::string write_distances(const std::filesystem::path& path, const std::vector<EpisodeSummary>& log) {
  std::string csv = "episode,distance_raced_m,steps,laps,end\n";
  double sum = 0.0, squares = 0.0, best = -1e300, worst = 1e300;
  for (std::size_t i = 0; i < log.size(); ++i) {
    char row[160];
    std::snprintf(row, sizeof row, "%zu,%.2f,%d,%d,%s\n", i, log[i].distance_raced, log[i].steps, log[i].laps,
                  std::string(to_string(log[i].reason)).c_str());
    csv += row;
    sum += log[i].distance_raced;
    best = std::max(best, log[i].distance_raced);
    worst = std::min(worst, log[i].distance_raced);
  }
  mapg::write_file_atomically(path, csv, "drive");
  const double n = static_cast<double>(log.size());
  const double mean = sum / n;
  for (const auto& e : log) squares += (e.distance_raced - mean) * (e.distance_raced - mean);
  char text[200];
  std::snprintf(text, sizeof text, "distance raced %.1f ± %.1f m (mean ± σ over %zu episodes; min %.1f, max %.1f)",
                mean, std::sqrt(squares / n), log.size(), worst, best);
  return text;
}

// A trained driver's schedule: --steps, the first --warmup of them before any update.
mapg::TrainConfig schedule_of(const Options& o) { return {.steps = o.steps, .warmup_steps = o.warmup}; }

template <class Agent>
int run_learning(const Options& o) {
  const std::filesystem::path dir = o.out;
  mapg::examples::create_directory_of("--out", dir);
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng train_rng = seed_rng.split();
  mapg::Rng eval_rng = seed_rng.split();

  TorcsEnv<float> env(load_track(o.env.track, shipped_track_dir()), env_config(o, o.env.config.random_start));
  Agent agent(env, mapg::MapgConfig{}, init_rng);
  std::string episodes = "episode,end_step,length,return,distance_raced_m,end,seconds\n";
  std::printf("training %s (M = %d) on %s (%.1f m) for %lld steps, seed %llu\n", o.driver.c_str(),
              static_cast<int>(agent.heads()), env.simulation().track().name().c_str(),
              env.simulation().track().length(), static_cast<long long>(o.steps),
              static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  const auto summary = mapg::train(env, agent, schedule_of(o), train_rng,
                                   {.on_episode = [&](const mapg::EpisodeRecord& r) {
                                     const auto& e = env.episode_log().back();
                                     char row[200];
                                     std::snprintf(row, sizeof row, "%lld,%lld,%lld,%.3f,%.2f,%s,%.3f\n",
                                                   static_cast<long long>(r.episode), static_cast<long long>(r.end_step),
                                                   static_cast<long long>(r.length), r.episode_return,
                                                   e.distance_raced, std::string(to_string(e.reason)).c_str(),
                                                   r.seconds);
                                     episodes += row;
                                   }});
  mapg::write_file_atomically(dir / "train_episodes.csv", episodes, "drive");
  std::printf("trained %lld steps (%lld episodes) in %.1f s, %.0f steps/s\n", static_cast<long long>(summary.steps),
              static_cast<long long>(summary.episodes), summary.seconds, summary.steps_per_second);

  mapg::UniformHead sampler;
  for (const std::string& spec : {o.env.track, o.validation}) {
    TorcsEnv<float> eval_env(load_track(spec, shipped_track_dir()), env_config(o, o.env.config.random_start));
    const auto evaluation = mapg::evaluate(eval_env, agent, sampler, o.eval_episodes, eval_rng);
    const auto name = eval_env.simulation().track().name();
    const std::string line = write_distances(dir / ("eval_" + name + ".csv"), eval_env.episode_log());
    std::printf("evaluation on %s: %s; return %s\n", name.c_str(), line.c_str(),
                mapg::format_evaluation(evaluation, "uniform").c_str());

    TorcsEnv<float> show(load_track(spec, shipped_track_dir()), env_config(o, false));
    mapg::Rng show_rng(o.seed);
    const auto e = drive_episode(
        show, [&](const mapg::Vector<float>& obs, const Sensors&) { return agent.act(obs, sampler, show_rng); },
        dir / ("drive_" + name), o.driver, show_rng, film_paths(o, name));
    print_summary(("  from the start line on " + name).c_str(), e, show.config().rules.control_period);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  bool list = false;
  CLI::App app("drive: a driver on a TORCS-style track, with a per-step CSV and a picture of its line", "drive");
  app.get_formatter()->column_width(40);
  add_flags(app, o, list);
  if (const auto status = mapg::examples::parse_flags(app, argc, argv, "drive")) return *status;
  if (list) {
    list_settings(o);
    return 0;
  }
  o.scr = o.scr || std::any_of(o.given.begin(), o.given.end(), [](const std::string& p) { return p.starts_with("scr."); });
  try {  // what the flags' own bounds cannot see: relations between settings, and the tracks named
    o.env.validate("env");
    o.client.validate("scr");
    o.scripted.validate("scripted");
    if (o.scr && (!o.video.empty() || !o.frames.empty())) {
      mapg::fail("drive", "--video and --frames film the built-in simulator; over SCR the car's position is the "
                 "server's");
    }
    if (!o.scr) (void)load_track(o.env.track, shipped_track_dir());
    if (!o.scr && o.driver != "scripted") {
      (void)load_track(o.validation, shipped_track_dir());
      const mapg::TrainConfig schedule = schedule_of(o);
      if (o.warmup >= o.steps) {
        mapg::fail("--warmup", "must be < --steps (", o.steps, "), or no update would ever run (got ", o.warmup, ")");
      }
      if (!mapg::updates_at_all(schedule, mapg::MapgConfig{}.batch_size)) {
        mapg::fail("--steps", "no update would ever run: the replay holds a batch of ", mapg::MapgConfig{}.batch_size,
                   " transitions after that many steps (got ", o.steps, ")");
      }
    }
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "drive: %s\nRun with --help for the flags.\n", e.what());
    return 2;
  }
  try {
    if (o.scr) return run_scr(o);
    if (o.driver == "scripted") return run_scripted(o);
    if (o.driver == "ddpg") return run_learning<mapg::Ddpg<TorcsEnv<float>>>(o);
    return run_learning<mapg::Mapg<TorcsEnv<float>, 10>>(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drive: %s\n", e.what());
    return 1;
  }
}
