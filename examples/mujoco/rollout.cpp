// rollout: runs a policy on a MuJoCo task and writes every step to a CSV file — the observation, the
// action, the reward and its terms, the end flags — for plots and for checking an env against another
// implementation.
//
// It shows the adapter on its own (examples/mujoco/mujoco_env.hpp and a task header) and the evaluation
// side of an agent: the policy is random (uniform in the action bounds), zero, or trained here first with
// MAPG/DDPG for --train-steps steps (mapg has no checkpoint format yet, so "trained" means trained in
// this process), then acted noise-free with the uniform head sampler.
//
//   rollout --env hopper --policy random --episodes 3 --seed 1 --out hopper.csv
//   rollout --env walker2d --policy trained --algo mapg --heads 10 --train-steps 50000 --out walker.csv

// `rollout --run DIR` instead rolls out the agent a train run saved, of any algorithm on any env, racing included
// (train/rollout_run.hpp):
//
//   rollout --run runs/hopper-td3-M1-s1 --episodes 3
//   rollout --run runs/pendulum-mapg-M10-s1 --sampler fixed:2 --out head2.csv

// Every setting of the task is a flag (`--env.ctrl_cost_weight 0.01`, `--env.terminate_when_unhealthy false`), made
// from the settings' descriptions of the task chosen by --env, as is the table `--list-settings` prints.
//
//   rollout --env hopper --policy random --episodes 3 --seed 1 --out hopper.csv
//   rollout --env walker2d --policy trained --algo mapg --heads 10 --train-steps 50000 --out walker.csv
//   rollout --env hopper --env.terminate_when_unhealthy false --env.max_episode_steps 200

#include "../common/frame_sink.hpp"
#include "../common/parse_flags.hpp"
#include "../common/process.hpp"
#include "../common/run_records.hpp"
#include "../common/settings_cli.hpp"
#include "../common/settings_table.hpp"
#include "half_cheetah.hpp"
#include "hopper.hpp"
#include "humanoid.hpp"
#include "mujoco_settings.hpp"
#include "offscreen_renderer.hpp"
#include "swimmer.hpp"
#include "walker2d.hpp"

#include <mapg/agents/mapg.hpp>
#include <mapg/samplers/uniform_head.hpp>
#include <mapg/train/atomic_file.hpp>
#include <mapg/train/loop.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace {

namespace mj = mapg::mujoco;
using mapg::examples::FrameSink;

struct Options {
  std::string env = "hopper";
  std::string policy = "random";  // random | zero | trained
  std::string algo = "mapg";
  int heads = 10;
  std::int64_t train_steps = 50000;
  int episodes = 1;
  std::uint64_t seed = 1;
  std::string out = "rollout.csv";
  std::string frames;  // a directory for one PNG per step, or none
  std::string video;   // an H.264 video of every step, or none
};

const std::vector<std::string> task_names{"hopper", "walker2d", "halfcheetah", "swimmer", "humanoid"};

// The flags of rollout but the task's settings.
void add_flags(CLI::App& app, Options& o, bool& list_settings) {
  using mapg::examples::add_count_option;
  app.add_option("--env", o.env, "the task: hopper, walker2d, halfcheetah, swimmer or humanoid")
      ->check(CLI::IsMember(task_names))
      ->capture_default_str();
  app.add_option("--policy", o.policy, "random (uniform in the bounds), zero, or trained")
      ->check(CLI::IsMember({"random", "zero", "trained"}))
      ->capture_default_str();
  app.add_option("--algo", o.algo, "for --policy trained: mapg or ddpg")
      ->check(CLI::IsMember({"mapg", "ddpg"}))
      ->capture_default_str();
  add_count_option(app, "--heads", o.heads, "for --policy trained with mapg: action heads", 1);
  add_count_option(app, "--train-steps", o.train_steps, "for --policy trained: training steps first", 0);
  add_count_option(app, "--episodes", o.episodes, "episodes to roll out", 1);
  app.add_option("--seed", o.seed, "seed of every random draw")->capture_default_str();
  app.add_option("--out", o.out, "the CSV file")
      ->check([](const std::string& out) { return out.empty() ? std::string("needs a file name") : std::string(); })
      ->capture_default_str();
  app.add_option("--frames", o.frames, "also draw every step headless (MuJoCo's renderer on EGL) to DIR/frame-NNNNN.png, "
                 "640x480, the camera tracking the torso from the side")->type_name("DIR")
      ->check([](const std::string& dir) { return dir.empty() ? std::string("needs a directory") : std::string(); });
  app.add_option("--video", o.video, "also draw every step to an H.264 video (through ffmpeg), at 1/dt frames per "
                 "second")->type_name("FILE.mp4")
      ->check([](const std::string& file) { return file.empty() ? std::string("needs a file name") : std::string(); });
  app.add_flag("--list-settings", list_settings, "print the task's settings as a Markdown table and exit");
}

// The task --env names, read before the full parse: which task's settings are flags depends on it. A bad or
// missing name is left to the full parse to report.
std::string task_named_by(int argc, char** argv) {
  CLI::App app;
  app.set_help_flag();
  app.allow_extras();
  std::string env = "hopper";
  app.add_option("--env", env);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError&) {
  }
  return env;
}

void append_number(std::string& out, double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, error == std::errc{} ? end : buffer);
}

// Rolls out `act(obs, rng)` for o.episodes episodes and returns the CSV text.
template <class Env, class Act>
std::string roll_out(const Options& o, Env& env, Act&& act, mapg::Rng& rng, double& total_return) {
  std::string csv = "episode,step,reward,forward,ctrl_cost,healthy,x_velocity,terminated,truncated";
  for (mapg::Index i = 0; i < env.observation_size(); ++i) csv += ",obs_" + std::to_string(i);
  for (mapg::Index i = 0; i < env.action_size(); ++i) csv += ",act_" + std::to_string(i);
  csv += "\r\n";
  total_return = 0.0;
  std::unique_ptr<mj::OffscreenRenderer> renderer;
  std::unique_ptr<FrameSink> sink;
  if (!o.frames.empty() || !o.video.empty()) {
    renderer = std::make_unique<mj::OffscreenRenderer>(env.model());
    sink = std::make_unique<FrameSink>(o.frames, o.video, renderer->width(), renderer->height(), 1.0 / env.dt());
  }
  for (int episode = 0; episode < o.episodes; ++episode) {
    auto obs = env.reset(rng);
    double episode_return = 0.0;
    for (int step = 1;; ++step) {
      const mapg::Vector<float> action = act(obs, rng);
      const auto result = env.step(action);
      const auto& terms = env.last_reward();
      total_return += static_cast<double>(result.reward);
      episode_return += static_cast<double>(result.reward);
      if (renderer) {
        char text[96];
        std::snprintf(text, sizeof text, "episode %d  step %d  return %.1f", episode + 1, step, episode_return);
        sink->add(renderer->render(env.data(), text));
      }
      csv += std::to_string(episode) + "," + std::to_string(step) + ",";
      for (const double v : {static_cast<double>(result.reward), terms.forward, terms.ctrl_cost, terms.healthy,
                             terms.x_velocity}) {
        append_number(csv, v);
        csv += ",";
      }
      csv += result.terminated ? "true," : "false,";
      csv += result.truncated ? "true" : "false";
      for (const float v : obs) {
        csv += ",";
        append_number(csv, static_cast<double>(v));
      }
      for (const float v : action) {
        csv += ",";
        append_number(csv, static_cast<double>(v));
      }
      csv += "\r\n";
      if (result.done()) break;
      obs = result.observation;
    }
  }
  if (sink) sink->finish();
  return csv;
}

template <class Env, class Agent>
std::string roll_out_trained(const Options& o, Env& env, Agent& agent, mapg::Rng& rng, double& total_return) {
  mapg::TrainConfig config{.steps = o.train_steps};
  config.warmup_steps = std::min<std::int64_t>(config.warmup_steps, o.train_steps / 2);
  config.progress.stream = stderr;
  mapg::Rng train_rng = rng.split();
  Env train_env(env.shared_model(), env.task(), env.options());
  const auto summary = mapg::train(train_env, agent, config, train_rng);
  std::printf("trained %lld steps (%lld episodes) in %.1f s\n", static_cast<long long>(summary.steps),
              static_cast<long long>(summary.episodes), summary.seconds);
  mapg::UniformHead sampler;
  return roll_out(o, env,
                  [&](const mapg::Vector<float>& obs, mapg::Rng& r) { return agent.act(obs, sampler, r); }, rng,
                  total_return);
}

template <class Env>
int run(const Options& o, const mj::MujocoSettings<typename Env::TaskType>& settings) {
  Env env = settings.make();
  mapg::Rng seed_rng(o.seed);
  mapg::Rng init_rng = seed_rng.split();
  mapg::Rng rng = seed_rng.split();
  double total = 0.0;
  std::string csv;
  if (o.policy == "trained") {
    if (o.algo == "ddpg") {
      mapg::Ddpg<Env> agent(env, mapg::MapgConfig{}, init_rng);
      csv = roll_out_trained(o, env, agent, rng, total);
    } else {
      mapg::MapgConfig config;
      config.heads = o.heads;
      mapg::Mapg<Env, mapg::dynamic_heads> agent(env, config, init_rng);
      csv = roll_out_trained(o, env, agent, rng, total);
    }
  } else {
    const bool zero = o.policy == "zero";
    csv = roll_out(
        o, env,
        [&](const mapg::Vector<float>&, mapg::Rng& r) {
          mapg::Vector<float> a = mapg::Vector<float>::Zero(env.action_size());
          if (zero) return a;
          for (mapg::Index i = 0; i < a.size(); ++i) {
            a[i] = static_cast<float>(mapg::uniform(r, env.action_low()[i], env.action_high()[i]));
          }
          return a;
        },
        rng, total);
  }
  mapg::write_file_atomically(o.out, csv, "rollout");
  std::printf("%s, %s policy: %d episode(s), mean return %.2f; wrote %s\n", o.env.c_str(), o.policy.c_str(),
              o.episodes, total / o.episodes, o.out.c_str());
  return 0;
}

// Parses the command line with the settings of task T as `--env.*` flags, then runs.
template <mj::Task T>
int parse_and_run(int argc, char** argv) {
  Options o;
  mj::MujocoSettings<T> settings;
  bool list = false;
  CLI::App app("rollout: a policy on a MuJoCo task (Gymnasium v4 semantics), one CSV row per step: episode, step,\n"
               "reward, forward, ctrl_cost, healthy, x_velocity, terminated, truncated, obs_0.., act_0..",
               "rollout");
  app.get_formatter()->column_width(40);
  app.footer("The env settings are those of the task --env names: rollout --env humanoid --help lists Humanoid's.\n"
             "rollout --run DIR rolls out a trained run's agent instead (rollout --run DIR --help).");
  add_flags(app, o, list);
  mapg::examples::add_setting_flags(app, settings, "env.", std::string("Env settings (") + std::string(T::name) + ")");
  if (const auto status = mapg::examples::parse_flags(app, argc, argv, "rollout")) return *status;
  if (list) {
    std::printf("%s", mapg::examples::settings_table(settings, "env.").c_str());
    return 0;
  }
  try {  // the relations between settings, which the flags' own bounds cannot see
    settings.validate();
  } catch (const mapg::Error& e) {
    std::fprintf(stderr, "rollout: %s\nRun with --help for the flags.\n", e.what());
    return 2;
  }
  return run<mj::TaskEnv<T>>(o, settings);
}

// `rollout --run DIR`: a trained run's agent, of any algorithm on any env, rolled out by the train program beside
// this one (`train --config DIR/config.json --rollout DIR`), which has every env and agent compiled in and draws the
// frames as the steps happen: the MuJoCo tasks through MuJoCo's renderer, the racing simulator from above.
int roll_out_run(int argc, char** argv) {
  std::string run;
  std::string sampler = "uniform";
  int episodes = 1;
  std::string out;
  std::string frames;
  std::string video;
  CLI::App app("rollout --run DIR: rolls out the agent a train run saved (DIR/agent.ckpt, with DIR/config.json's\n"
               "settings), noise-free, one CSV row per step: episode, step, reward, obs_0.., act_0.., head,\n"
               "heads_action_sigma, and on a MuJoCo task qpos_0... With the run's seed and first sampler it replays\n"
               "the run's evaluation episodes. --frames and --video draw the steps of a MuJoCo or racing run.",
               "rollout");
  app.add_option("--run", run, "the run's directory")->required()->type_name("DIR");
  app.add_option("--sampler", sampler, "the head sampler: uniform, greedy or fixed:k")->capture_default_str();
  mapg::examples::add_count_option(app, "--episodes", episodes, "episodes to roll out", 1);
  app.add_option("--out", out, "the CSV file (default DIR/rollout-<sampler>.csv)")->type_name("FILE");
  app.add_option("--frames", frames,
                 "also draw every step headless to DIR/frame-NNNNN.png: a MuJoCo task with MuJoCo's renderer on EGL, "
                 "the racing simulator from above")
      ->type_name("DIR");
  app.add_option("--video", video, "also draw every step to an H.264 video (through ffmpeg), at 1/dt frames per second")
      ->type_name("FILE.mp4");
  if (const auto status = mapg::examples::parse_flags(app, argc, argv, "rollout")) return *status;

  const std::filesystem::path config_file = std::filesystem::path(run) / "config.json";
  if (std::error_code error; !std::filesystem::is_regular_file(config_file, error)) {
    std::fprintf(stderr, "rollout: --run %s: not a directory of a train run (it has no config.json)\n", run.c_str());
    return 2;
  }
  if (!frames.empty() || !video.empty()) {
    // Read as train reads it: a config.json that does not fit is refused naming the file and the key.
    const std::string task =
        mapg::examples::parse_config_record(mapg::read_file(config_file, "rollout"), config_file.string()).env;
    const bool mujoco = std::find(task_names.begin(), task_names.end(), task) != task_names.end();
    if (!mujoco && !task.starts_with("torcs")) {
      std::fprintf(stderr, "rollout: --frames and --video draw the MuJoCo tasks and the racing simulator; %s is a run "
                   "on %s\n", run.c_str(), task.c_str());
      return 2;
    }
  }
  if (out.empty()) {
    std::string label = sampler;
    std::replace(label.begin(), label.end(), ':', '-');
    out = (std::filesystem::path(run) / ("rollout-" + label + ".csv")).string();
  }
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) mapg::fail("rollout", "cannot find its own location, and so the train program beside it");
  std::vector<std::string> args{(self.parent_path() / "train").string(),
                                "--config", config_file.string(),
                                "--rollout", run, "--rollout-sampler", sampler,
                                "--rollout-episodes", std::to_string(episodes), "--rollout-out", out,
                                "--quiet"};
  if (!frames.empty()) args.insert(args.end(), {"--rollout-frames", frames});
  if (!video.empty()) args.insert(args.end(), {"--rollout-video", video});
  const mapg::examples::ProcessResult result = mapg::examples::run_process(args);
  if (!result.ok()) return result.exit_code != 0 ? result.exit_code : 1;
  return 0;
}

int dispatch(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--run" || arg.starts_with("--run=")) return roll_out_run(argc, argv);
  }
  const std::string task = task_named_by(argc, argv);
  if (task == "walker2d") return parse_and_run<mj::Walker2d>(argc, argv);
  if (task == "halfcheetah") return parse_and_run<mj::HalfCheetah>(argc, argv);
  if (task == "swimmer") return parse_and_run<mj::Swimmer>(argc, argv);
  if (task == "humanoid") return parse_and_run<mj::Humanoid>(argc, argv);
  return parse_and_run<mj::Hopper>(argc, argv);  // hopper, or a bad name the parse reports
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return dispatch(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rollout: %s\n", e.what());
    return 1;
  }
}
