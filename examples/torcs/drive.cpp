// drive: runs a driver on a TORCS-style track and writes what it did — a per-step CSV and a top-down
// SVG/PNG of the driven line coloured by speed. The driver is the rule-based ScriptedDriver, or an agent
// (DDPG, or MAPG with 10 heads) that `drive` first trains with mapg::train and evaluates with
// mapg::evaluate on the training and a validation track: the thesis's driving check (§5.3.2), whose
// metric is the distance raced per episode. With --scr the scripted driver drives over the SCR protocol.
//
//   drive --track oval --out runs/oval                       # the scripted driver, one lap-long episode
//   drive --driver mapg --track ridge --validation canyon --steps 100000 --out runs/mapg
//   drive --scr 127.0.0.1:3001 --out runs/scr                 # against torcs_server or a real TORCS

#include "mapg/mapg.hpp"
#include "torcs/picture.hpp"
#include "torcs/scr_client_env.hpp"
#include "torcs/scripted_driver.hpp"
#include "torcs/torcs_env.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace mapg::torcs;

struct Options {
  std::string track = "oval";
  std::string validation = "canyon";
  std::string driver = "scripted";
  std::string scr;  // host:port
  std::string out = "drive-out";
  std::int64_t steps = 100000;
  std::int64_t warmup = 1000;
  int eval_episodes = 100;
  int episode_steps = 2500;
  double brake_low = -1.0;
  double control_period = 0.04;
  std::uint64_t seed = 1;
};

[[noreturn]] void usage(const std::string& problem) {
  const bool help = problem.empty();
  if (!help) std::fprintf(stderr, "drive: %s\n", problem.c_str());
  std::fprintf(help ? stdout : stderr,
               "usage: drive [--track NAME|FILE] [--driver scripted|ddpg|mapg] [--steps N] [--warmup N]\n"
               "             [--validation NAME|FILE] [--eval-episodes N] [--episode-steps N] [--brake-low X]\n"
               "             [--control-period S] [--seed N] [--scr HOST:PORT] [--out DIR]\n");
  std::exit(help ? 0 : 2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage("option " + a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--track") o.track = next();
      else if (a == "--validation") o.validation = next();
      else if (a == "--driver") o.driver = next();
      else if (a == "--scr") o.scr = next();
      else if (a == "--out") o.out = next();
      else if (a == "--steps") o.steps = std::stoll(next());
      else if (a == "--warmup") o.warmup = std::stoll(next());
      else if (a == "--eval-episodes") o.eval_episodes = std::stoi(next());
      else if (a == "--episode-steps") o.episode_steps = std::stoi(next());
      else if (a == "--brake-low") o.brake_low = std::stod(next());
      else if (a == "--control-period") o.control_period = std::stod(next());
      else if (a == "--seed") o.seed = std::stoull(next());
      else if (a == "--help" || a == "-h") usage("");
      else usage("unknown option " + a);
    } catch (const std::logic_error&) {
      usage("bad value for " + a);
    }
  }
  if (o.driver != "scripted" && o.driver != "ddpg" && o.driver != "mapg") usage("unknown driver " + o.driver);
  return o;
}

TorcsEnvConfig env_config(const Options& o, bool random_start) {
  TorcsEnvConfig c;
  c.rules.control_period = o.control_period;
  c.rules.max_episode_steps = o.episode_steps;
  c.random_start = random_start;
  c.brake_action_low = o.brake_low;
  return c;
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

// Drives one episode from the start line with `policy(observation, sensors) -> action` and writes
// <stem>.csv/.svg/.png. Returns the episode's summary.
template <class Policy>
EpisodeSummary drive_episode(TorcsEnv<float>& env, Policy&& policy, const std::filesystem::path& stem,
                             const std::string& title, mapg::Rng& rng) {
  Trace trace;
  auto obs = env.reset(rng);
  trace.add(0, env.simulation(), env.sensors(), 0, 0, 0, 0);
  for (;;) {
    const mapg::Vector<float> action = policy(obs, env.sensors());
    auto r = env.step(action);
    trace.add(env.episode_step(), env.simulation(), env.sensors(), action[0], action[1], std::max(0.0f, action[2]),
              r.reward);
    if (r.done()) break;
    obs = std::move(r.observation);
  }
  auto csv = stem;
  csv += ".csv";
  mapg::write_file_atomically(csv, trace.csv, "drive");
  write_track_pictures(stem, env.simulation().track(), trace.line, title);
  return env.episode_log().back();
}

void print_summary(const char* what, const EpisodeSummary& e, double control_period) {
  std::printf("%s: %.1f m raced in %d steps (%.1f s), %d laps, ended: %s\n", what, e.distance_raced, e.steps,
              e.steps * control_period, e.laps, std::string(to_string(e.reason)).c_str());
}

int run_scripted(const Options& o) {
  std::filesystem::create_directories(o.out);
  TorcsEnv<float> env(load_track(o.track, shipped_track_dir()), env_config(o, false));
  ScriptedDriver driver;
  mapg::Rng rng(o.seed);
  double top = 0.0;
  const auto e = drive_episode(
      env,
      [&](const mapg::Vector<float>&, const Sensors& s) {
        top = std::max(top, s.speed_x);
        const CarControl c = driver.drive(s);
        mapg::Vector<float> a(3);
        a << static_cast<float>(c.steer), static_cast<float>(c.accel), static_cast<float>(c.brake);
        return a;
      },
      std::filesystem::path(o.out) / "drive", "scripted driver", rng);
  print_summary("scripted driver", e, o.control_period);
  std::printf("top speed %.1f km/h; last lap %.2f s\n", top, env.sensors().last_lap_time);
  std::printf("wrote %s/drive.csv, drive.svg, drive.png\n", o.out.c_str());
  return 0;
}

int run_scr(const Options& o) {
  const auto colon = o.scr.rfind(':');
  if (colon == std::string::npos) usage("--scr needs HOST:PORT");
  ScrClientConfig config;
  config.host = o.scr.substr(0, colon);
  config.port = static_cast<std::uint16_t>(std::stoi(o.scr.substr(colon + 1)));
  config.rules.control_period = o.control_period;
  config.rules.max_episode_steps = o.episode_steps;
  ScrClientEnv<float> env(config);
  ScriptedDriver driver;
  mapg::Rng rng(o.seed);
  env.reset(rng);
  int steps = 0;
  for (;;) {
    const CarControl c = driver.drive(env.sensors());
    mapg::Vector<float> a(3);
    a << static_cast<float>(c.steer), static_cast<float>(c.accel), static_cast<float>(c.brake);
    const auto r = env.step(a);
    ++steps;
    if (r.done()) break;
  }
  env.close();
  print_summary("scripted driver over SCR", env.episode_log().back(), o.control_period);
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

template <class Agent>
int run_learning(const Options& o) {
  const std::filesystem::path dir = o.out;
  std::filesystem::create_directories(dir);
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng train_rng = seed_rng.split();
  mapg::Rng eval_rng = seed_rng.split();

  TorcsEnv<float> env(load_track(o.track, shipped_track_dir()), env_config(o, true));
  Agent agent(env, mapg::MapgConfig{}, init_rng);
  std::string episodes = "episode,end_step,length,return,distance_raced_m,end,seconds\n";
  std::printf("training %s (M = %d) on %s (%.1f m) for %lld steps, seed %llu\n", o.driver.c_str(),
              static_cast<int>(agent.heads()), env.simulation().track().name().c_str(),
              env.simulation().track().length(), static_cast<long long>(o.steps),
              static_cast<unsigned long long>(o.seed));
  std::fflush(stdout);
  const auto summary = mapg::train(env, agent, {.steps = o.steps, .warmup_steps = o.warmup}, train_rng,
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
  for (const std::string& spec : {o.track, o.validation}) {
    TorcsEnv<float> eval_env(load_track(spec, shipped_track_dir()), env_config(o, true));
    const auto evaluation = mapg::evaluate(eval_env, agent, sampler, o.eval_episodes, eval_rng);
    const auto name = eval_env.simulation().track().name();
    const std::string line = write_distances(dir / ("eval_" + name + ".csv"), eval_env.episode_log());
    std::printf("evaluation on %s: %s; return %s\n", name.c_str(), line.c_str(),
                mapg::format_evaluation(evaluation, "uniform").c_str());

    TorcsEnv<float> show(load_track(spec, shipped_track_dir()), env_config(o, false));
    mapg::Rng show_rng(o.seed);
    const auto e = drive_episode(
        show, [&](const mapg::Vector<float>& obs, const Sensors&) { return agent.act(obs, sampler, show_rng); },
        dir / ("drive_" + name), o.driver, show_rng);
    print_summary(("  from the start line on " + name).c_str(), e, o.control_period);
  }
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    if (!o.scr.empty()) return run_scr(o);
    if (o.driver == "scripted") return run_scripted(o);
    if (o.driver == "ddpg") return run_learning<mapg::Ddpg<TorcsEnv<float>>>(o);
    return run_learning<mapg::Mapg<TorcsEnv<float>, 10>>(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drive: %s\n", e.what());
    return 1;
  }
}
