// update_bench: throughput of one MAPG update (thesis Algorithm 1, Eq. 4.2) on the library's agent.
// For each case of a grid of hidden widths, (observation, action) shapes, head counts M and batch sizes it fills the
// agent's replay with random transitions, times `agent.update(rng)` (replay sampling included) and prints
// updates/s, µs/update, the GFLOP/s the update's matrix products achieve and their fraction of the float
// GEMM peak measured first in the same binary. bench/torch_reference.py times the same update in PyTorch.

#include <mapg/mapg.hpp>
#include <mapg/nn/gemm.hpp>

#include <Eigen/Core>

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using mapg::Index;
using Clock = std::chrono::steady_clock;

constexpr Index replay_fill = 10'000;  // random transitions remembered before timing
constexpr std::array<int, 5> grid_heads{1, 5, 10, 20, 50};
constexpr std::array<Index, 2> grid_batches{64, 256};
// MuJoCo-sized shapes: Pendulum, Hopper, HalfCheetah/Walker2d, TORCS (29 sensors, 3 controls), Humanoid.
constexpr std::array<std::pair<Index, Index>, 5> grid_shapes{{{3, 1}, {11, 3}, {17, 6}, {29, 3}, {376, 17}}};

// The two hidden layers, alike in actor and critic: the thesis's 64-64 (§5.2.1, the default grid), the
// 256-256 that SAC and today's TD3 (Fujimoto's code, CleanRL) use, and the TD3 paper's 400-300.
struct Widths {
  Index first = 64, second = 64;
  friend bool operator<(const Widths& a, const Widths& b) {
    return std::pair{a.first, a.second} < std::pair{b.first, b.second};
  }
};
constexpr std::array<Widths, 3> known_widths{{{64, 64}, {256, 256}, {400, 300}}};

std::string to_string(const Widths& widths) {
  return std::to_string(widths.first) + "-" + std::to_string(widths.second);
}

// An env that only has a shape: the bench remembers transitions and calls update, it never steps.
struct ShapeEnv {
  using Scalar = float;

  ShapeEnv(Index observation_size, Index action_size)
      : observation_size_(observation_size),
        low_(mapg::Vector<float>::Constant(action_size, -1.0f)),
        high_(mapg::Vector<float>::Constant(action_size, 1.0f)) {}

  [[nodiscard]] std::string_view name() const { return "shape"; }
  [[nodiscard]] Index observation_size() const { return observation_size_; }
  [[nodiscard]] Index action_size() const { return low_.size(); }
  [[nodiscard]] const mapg::Vector<float>& action_low() const { return low_; }
  [[nodiscard]] const mapg::Vector<float>& action_high() const { return high_; }
  mapg::Vector<float> reset(mapg::Rng&) { return mapg::Vector<float>::Zero(observation_size_); }
  mapg::Step<float> step(const mapg::Vector<float>&) {
    return {mapg::Vector<float>::Zero(observation_size_), 0.0f, false, true};
  }

private:
  Index observation_size_;
  mapg::Vector<float> low_, high_;
};
static_assert(mapg::Env<ShapeEnv>, "ShapeEnv must satisfy mapg::Env");

template <int M>
using AgentFor = std::conditional_t<M == 1, mapg::Ddpg<ShapeEnv>, mapg::Mapg<ShapeEnv, M>>;

struct Case {
  Widths widths;
  Index obs = 0, act = 0;
  int heads = 1;
  Index batch = 64;
};

struct Options {
  std::optional<std::pair<Index, Index>> filter;
  std::optional<int> heads;
  std::optional<Index> batch;
  std::vector<Widths> widths{known_widths[0]};
  double seconds = 1.0;
  int repeats = 3;
  double warmup_seconds = 0.2;
  mapg::CriticTarget target = mapg::CriticTarget::mean_over_heads;
  bool layer_norm = false;
};

// FLOPs of one update, 2·m·n·k for each matrix product (an m x k matrix times a k x n one), forward and
// backward; elementwise work (activations, Adam, soft updates, replay gathering) is not counted. O, A, M,
// B: observation and action sizes, heads, batch; H and G the first and second hidden widths (64 and 64 in
// the thesis), alike in actor and critic. Products that the work needs once per state are counted once per
// state (that is what the agent computes, Critic::predict_heads).
//
// 1. Target (no gradient), T = M·B action columns for the mean over heads (Eq. 4.2), B for a sampled head:
//    target actor   H×O·O×B,  G×H·H×B,  MA×G·G×B
//    target critic  H×O·O×B (W1 s'),  G×H·H×B (W2h h1, shared by the heads),  G×A·A×T (W2a a'),  1×G·G×T
// 2. Critic step on (s, a):
//    forward   H×O·O×B,  G×H·H×B,  G×A·A×B,  1×G·G×B
//    backward  1×B·B×G (dW3),  G×1·1×B (dh2),  G×B·B×H (dW2h),  G×B·B×A (dW2a),  H×G·G×B (dh1),
//              H×B·B×O (dW1)
// 3. Actor step:
//    actor forward   H×O·O×B,  G×H·H×B,  MA×G·G×B (every head is computed)
//    critic forward  H×O·O×B,  G×H·H×B,  G×A·A×B,  1×G·G×B (with the updated critic)
//    critic to action  G×1·1×B (dh2),  A×G·G×B (da); the critic's parameter gradients are not needed
//    actor backward  MA×B·B×G (dW3),  G×MA·MA×B (dh2),  G×B·B×H (dW2),  H×G·G×B (dh1),  H×B·B×O (dW1).
//    The last layer's products are counted at their full M·A height: only head j's rows of each column are
//    non-zero (thesis §4.3), but the products run over all of them.
// 4. Soft target update: elementwise.
double update_flops(const Case& c, mapg::CriticTarget target) {
  const auto gemm = [](double m, double n, double k) { return 2.0 * m * n * k; };
  const double O = static_cast<double>(c.obs), A = static_cast<double>(c.act), B = static_cast<double>(c.batch);
  const double H = static_cast<double>(c.widths.first), G = static_cast<double>(c.widths.second);
  const double MA = static_cast<double>(c.heads) * A;
  const double T = target == mapg::CriticTarget::mean_over_heads ? static_cast<double>(c.heads) * B : B;

  const double actor_forward = gemm(H, B, O) + gemm(G, B, H) + gemm(MA, B, G);
  const double critic_forward = gemm(H, B, O) + gemm(G, B, H) + gemm(G, B, A) + gemm(1, B, G);

  const double step1 = actor_forward + gemm(H, B, O) + gemm(G, B, H) + gemm(G, T, A) + gemm(1, T, G);
  const double step2 = critic_forward + gemm(1, G, B) + gemm(G, B, 1) + gemm(G, H, B) + gemm(G, A, B) +
                       gemm(H, B, G) + gemm(H, O, B);
  const double step3 = actor_forward + critic_forward + gemm(G, B, 1) + gemm(A, B, G) + gemm(MA, G, B) +
                       gemm(G, B, MA) + gemm(G, H, B) + gemm(H, B, G) + gemm(H, O, B);
  return step1 + step2 + step3;
}

// A timed window: its rate (updates or GFLOP per second), the share of its wall time this process was on a
// CPU (below 100 % another process took turns on the core, and the rate understates the speed), and the rate
// of its fastest single update (or product), timed by this thread's CPU clock. On a loaded machine the
// scheduler takes the core away for milliseconds at a time, so a window's rate falls with the load; the CPU
// time of an update leaves the time it waited out, and the least of some hundred updates is the speed of the
// code itself, measured the same way on both sides of a comparison (torch_reference.py uses the same clock).
struct Timing {
  double rate = 0;
  double cpu_share = 0;
  double fastest = 0;
  double faults = 0;  // minor page faults per update: first touches of fresh memory, e.g. of an mmap'ed block
};

double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Best rate of C = A·B for n x n float matrices with Eigen's GEMM kernel, by this thread's CPU time per
// product, over at least `reps` products and at least `min_seconds`, and the share of that window's wall time
// spent on a CPU.
//
// Nothing of it is freed before the process ends: the matrices are kept, and the products pack into one
// scratch (mapg::detail::multiply, Eigen's kernel and blocking) instead of mallocing Eigen's packing blocks.
// glibc raises its mmap threshold to the size of any mmap'ed block that is freed, so freeing these blocks of
// several MiB would let every later allocation of a few hundred KiB come from the heap without a page fault:
// the bench would hide a per-update allocation of the code it measures, which is exactly what an
// ordinary program that does no such large product first pays for.
Timing eigen_sgemm_gflops(Index n, int reps, double min_seconds = 0) {
  struct Product {
    Eigen::MatrixXf a, b, c;
    mapg::detail::GemmScratch<float> scratch;
  };
  static std::map<Index, Product> kept;  // see above: never freed
  Product& p = kept[n];
  if (p.a.size() == 0) {
    mapg::Rng rng(7);
    p.a.resize(n, n);
    p.b.resize(n, n);
    p.c.resize(n, n);
    for (Index i = 0; i < p.a.size(); ++i) {
      p.a.data()[i] = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
      p.b.data()[i] = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
    }
  }
  auto& [a, b, c, scratch] = p;
  mapg::detail::multiply(c, a, b, scratch);  // warm-up: page in, pack once
  double best = 1e300;
  const std::clock_t cpu_start = std::clock();
  const auto window = Clock::now();
  for (int r = 0; r < reps || seconds_since(window) < min_seconds; ++r) {
    const double start = thread_cpu_seconds();
    mapg::detail::multiply(c, a, b, scratch);
    best = std::min(best, thread_cpu_seconds() - start);
  }
  const double cpu_share = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC / seconds_since(window);
  if (!c.allFinite()) mapg::fail("update_bench", "GEMM produced a non-finite value");
  const double flops = 2.0 * static_cast<double>(n) * static_cast<double>(n) * static_cast<double>(n);
  return {flops / best / 1e9, cpu_share, flops / best / 1e9, 0.0};
}

// Updates per second for one case: the best of `repeats` timed windows (the machine may be shared; a window
// that another process interrupted is slower, never faster). The agent samples its batch inside update().
template <int M>
Timing time_case(const Case& c, const Options& options) {
  const ShapeEnv env(c.obs, c.act);
  mapg::MapgConfig config{};
  config.batch_size = c.batch;
  config.actor_hidden = {c.widths.first, c.widths.second};
  config.critic_hidden = {c.widths.first, c.widths.second};
  config.replay_capacity = 100'000;
  config.target = options.target;
  config.layer_norm = options.layer_norm;
  mapg::Rng rng(static_cast<std::uint64_t>(1000 * c.obs + 100 * c.act + 10 * M + c.batch));
  AgentFor<M> agent(env, config, rng);

  mapg::Vector<float> observation(c.obs), action(c.act), next_observation(c.obs);
  for (Index t = 0; t < replay_fill; ++t) {
    for (Index i = 0; i < c.obs; ++i) observation(i) = static_cast<float>(mapg::standard_normal(rng));
    for (Index i = 0; i < c.act; ++i) action(i) = static_cast<float>(mapg::uniform(rng, -1.0, 1.0));
    for (Index i = 0; i < c.obs; ++i) next_observation(i) = static_cast<float>(mapg::standard_normal(rng));
    const int head = static_cast<int>(mapg::uniform_index(rng, M));
    const auto reward = static_cast<float>(mapg::standard_normal(rng));
    const bool terminated = mapg::uniform01(rng) < 0.01;
    agent.remember(observation, action, head, reward, next_observation, terminated);
  }

  double checksum = 0;
  const auto run = [&](double seconds) {
    long long count = 0;
    double shortest = 1e300;
    const long faults_start = minor_faults();
    const std::clock_t cpu_start = std::clock();
    const auto start = Clock::now();
    double last = thread_cpu_seconds();
    double elapsed = 0;
    do {
      checksum += agent.update(rng).critic_loss;
      ++count;
      const double now = thread_cpu_seconds();
      shortest = std::min(shortest, now - last);
      last = now;
      elapsed = seconds_since(start);
    } while (elapsed < seconds || count < 3);
    const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const auto faults = static_cast<double>(minor_faults() - faults_start) / static_cast<double>(count);
    return Timing{static_cast<double>(count) / elapsed, cpu / elapsed, 1.0 / shortest, faults};
  };
  run(options.warmup_seconds);
  Timing best;
  double fastest = 0;
  for (int r = 0; r < options.repeats; ++r) {
    const Timing window = run(options.seconds);
    if (window.rate > best.rate) best = window;
    fastest = std::max(fastest, window.fastest);
  }
  best.fastest = fastest;
  if (!std::isfinite(checksum)) mapg::fail("update_bench", "a critic loss was not finite");
  return best;
}

using CaseTimer = Timing (*)(const Case&, const Options&);

CaseTimer timer_for(int heads) {
  switch (heads) {
    case 1: return &time_case<1>;
    case 5: return &time_case<5>;
    case 10: return &time_case<10>;
    case 20: return &time_case<20>;
    case 50: return &time_case<50>;
    default: return nullptr;
  }
}

void print_help() {
  std::printf(
      "update_bench: updates/s of the MAPG agent's update, and its GFLOP/s against this machine's SGEMM peak.\n"
      "\n"
      "  --widths LIST      hidden widths of actor and critic, comma-separated from 64 (64-64), 256 (256-256)\n"
      "                     and 400-300 (default: 64)\n"
      "  --filter OBS,ACT   only the shape OBS,ACT (default: the grid 3,1 11,3 17,6 29,3 376,17)\n"
      "  --heads M          only M heads, one of 1 5 10 20 50 (1 is DDPG; default: all)\n"
      "  --batch B          only batch size B (default: 64 and 256; any B > 0)\n"
      "  --seconds S        seconds per timed window (default 1)\n"
      "  --repeats R        timed windows per case; the best is reported (default 3)\n"
      "  --warmup S         untimed warm-up seconds per case (default 0.2)\n"
      "  --target sampled   the sampled-head critic target; `mean` (default) is the mean over heads, Eq. 4.2\n"
      "  --layer-norm on    LayerNorm in every hidden layer of actor and critic, as baselines2018 has them\n"
      "                     (default off; its elementwise work is not counted in GFLOP/s)\n"
      "  --help             this text\n"
      "\n"
      "Run it on one core: taskset -c 1 ./update_bench\n"
      "The wide cases: --widths 256,400-300 --filter 17,6 --heads 1 --batch 256\n");
}

template <class T>
T parse_number(std::string_view text, std::string_view flag) {
  T value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) {
    mapg::fail("update_bench " + std::string(flag), "expected a number, got '", text, "'");
  }
  return value;
}

double parse_seconds(std::string_view text, std::string_view flag) {
  const auto value = parse_number<double>(text, flag);
  if (!(value >= 0) || !std::isfinite(value)) {
    mapg::fail("update_bench " + std::string(flag), "expected a non-negative number of seconds, got '", text, "'");
  }
  return value;
}

std::vector<Widths> parse_widths(std::string_view list) {
  std::vector<Widths> widths;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string_view name = list.substr(start, comma - start);
    const auto known = std::find_if(known_widths.begin(), known_widths.end(), [&](const Widths& w) {
      return name == to_string(w) || (w.first == w.second && name == std::to_string(w.first));
    });
    if (known == known_widths.end()) {
      mapg::fail("update_bench --widths", "expected 64, 256 or 400-300 (comma-separated), got '", name, "'");
    }
    widths.push_back(*known);
    start = comma + 1;
  }
  return widths;
}

// Returns nullopt after --help.
std::optional<Options> parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      print_help();
      return std::nullopt;
    }
    if (i + 1 >= argc) mapg::fail("update_bench " + std::string(flag), "unknown flag or missing value (see --help)");
    const std::string_view value = argv[++i];
    if (flag == "--widths") {
      options.widths = parse_widths(value);
    } else if (flag == "--filter") {
      const auto comma = value.find(',');
      if (comma == std::string_view::npos) mapg::fail("update_bench --filter", "expected OBS,ACT, got '", value, "'");
      const auto obs = parse_number<Index>(value.substr(0, comma), flag);
      const auto act = parse_number<Index>(value.substr(comma + 1), flag);
      if (obs <= 0 || act <= 0) mapg::fail("update_bench --filter", "sizes must be positive, got '", value, "'");
      options.filter = std::pair{obs, act};
    } else if (flag == "--heads") {
      const int heads = parse_number<int>(value, flag);
      if (timer_for(heads) == nullptr) {
        mapg::fail("update_bench --heads", "M is a compile-time parameter; this binary has 1 5 10 20 50, got ", heads);
      }
      options.heads = heads;
    } else if (flag == "--batch") {
      const auto batch = parse_number<Index>(value, flag);
      if (batch <= 0) mapg::fail("update_bench --batch", "must be positive, got ", batch);
      options.batch = batch;
    } else if (flag == "--seconds") {
      options.seconds = parse_seconds(value, flag);
    } else if (flag == "--repeats") {
      options.repeats = parse_number<int>(value, flag);
      if (options.repeats < 1) mapg::fail("update_bench --repeats", "must be at least 1, got ", options.repeats);
    } else if (flag == "--warmup") {
      options.warmup_seconds = parse_seconds(value, flag);
    } else if (flag == "--target") {
      if (value == "sampled") {
        options.target = mapg::CriticTarget::sampled_head;
      } else if (value == "mean") {
        options.target = mapg::CriticTarget::mean_over_heads;
      } else {
        mapg::fail("update_bench --target", "expected 'sampled' or 'mean', got '", value, "'");
      }
    } else if (flag == "--layer-norm") {
      if (value != "on" && value != "off") {
        mapg::fail("update_bench --layer-norm", "expected 'on' or 'off', got '", value, "'");
      }
      options.layer_norm = value == "on";
    } else {
      mapg::fail("update_bench " + std::string(flag), "unknown flag (see --help)");
    }
  }
  return options;
}

int run(const Options& options) {
  Eigen::setNbThreads(1);
  std::printf("Eigen %d.%d.%d, %s, Eigen::nbThreads() = %d, float32\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
              EIGEN_MINOR_VERSION, Eigen::SimdInstructionSetsInUse(), Eigen::nbThreads());
  // The peak is the larger of the best 1024² and the best 512² product by CPU time (a larger peak only lowers
  // of_peak): on a loaded core a long product's CPU time still pays for the caches others evicted meanwhile.
  const Timing peak_timing = eigen_sgemm_gflops(1024, 20, 1.0);
  const Timing peak_512 = eigen_sgemm_gflops(512, 100, 0.5);
  const double peak = std::max(peak_timing.rate, peak_512.rate);
  std::printf("SGEMM peak (Eigen, best 1024x1024 * 1024x1024 over 1 s: %.1f GFLOP/s, cpu %.0f%%; best 512x512 "
              "* 512x512: %.1f): %.1f GFLOP/s\n",
              peak_timing.rate, 100.0 * peak_timing.cpu_share, peak_512.rate, peak);
  std::printf("SGEMM 64x64 * 64x64 and 256x256 * 256x256 for scale (best of 200): %.1f and %.1f GFLOP/s\n",
              eigen_sgemm_gflops(64, 200).rate, eigen_sgemm_gflops(256, 200).rate);
  std::printf("critic target: %s; hidden layers: %s; replay: %lld random transitions, sampled inside each update; "
              "best of %d windows of %.2f s per case\n",
              std::string(mapg::to_string(options.target)).c_str(), options.layer_norm ? "LayerNorm" : "plain",
              static_cast<long long>(replay_fill), options.repeats, options.seconds);
  std::printf("%7s %4s %4s %3s %5s %13s %13s %8s %8s %5s %11s %8s %7s\n", "widths", "obs", "act", "M", "batch",
              "updates_per_s", "us_per_update", "GFLOP/s", "of_peak", "cpu%", "fastest_us", "of_peak", "faults");
  std::fflush(stdout);

  std::vector<std::pair<Index, Index>> shapes(grid_shapes.begin(), grid_shapes.end());
  if (options.filter) shapes = {*options.filter};
  std::vector<Index> batches(grid_batches.begin(), grid_batches.end());
  if (options.batch) batches = {*options.batch};
  std::vector<int> heads(grid_heads.begin(), grid_heads.end());
  if (options.heads) heads = {*options.heads};

  // (widths, shape, batch) -> M -> rate
  std::map<std::tuple<Widths, std::pair<Index, Index>, Index>, std::map<int, double>> rates;
  for (const Widths& widths : options.widths) {
    for (const auto& shape : shapes) {
      for (const Index batch : batches) {
        for (const int m : heads) {
          const Case c{widths, shape.first, shape.second, m, batch};
          const Timing timing = timer_for(m)(c, options);
          const double rate = timing.rate;
          const double flops = update_flops(c, options.target);
          const double gflops = flops * rate / 1e9;
          std::printf("%7s %4lld %4lld %3d %5lld %13.1f %13.2f %8.2f %7.1f%% %5.0f %11.2f %7.1f%% %7.1f\n",
                      to_string(widths).c_str(), static_cast<long long>(c.obs), static_cast<long long>(c.act), m,
                      static_cast<long long>(batch), rate, 1e6 / rate, gflops, 100.0 * gflops / peak,
                      100.0 * timing.cpu_share, 1e6 / timing.fastest, 100.0 * flops * timing.fastest / 1e9 / peak,
                      timing.faults);
          std::fflush(stdout);
          rates[{widths, shape, batch}][m] = rate;
        }
      }
    }
  }

  // Measured again after the grid: a first measurement slowed by another process would overstate of_peak.
  const Timing after = eigen_sgemm_gflops(1024, 20, 1.0);
  const double peak_after = std::max(after.rate, eigen_sgemm_gflops(512, 100, 0.5).rate);
  std::printf("\nSGEMM peak again after the grid: %.1f GFLOP/s (cpu %.0f%%)%s\n", peak_after, 100.0 * after.cpu_share,
              peak_after > 1.1 * peak ? " -- more than 10% above the first: of_peak above is overstated, rerun" : "");

  bool printed_header = false;
  for (const auto& [key, by_heads] : rates) {
    const auto ddpg = by_heads.find(1);
    const auto mapg10 = by_heads.find(10);
    if (ddpg == by_heads.end() || mapg10 == by_heads.end()) continue;
    if (!printed_header) {
      std::printf("\ntime ratio MAPG<10> (%s target) / DDPG, goal <= 2.5\n%7s %4s %4s %5s %7s\n",
                  std::string(mapg::to_string(options.target)).c_str(), "widths", "obs", "act", "batch", "ratio");
      printed_header = true;
    }
    const auto& [widths, shape, batch] = key;
    const double ratio = ddpg->second / mapg10->second;
    std::printf("%7s %4lld %4lld %5lld %7.2f%s\n", to_string(widths).c_str(), static_cast<long long>(shape.first),
                static_cast<long long>(shape.second), static_cast<long long>(batch), ratio,
                ratio <= 2.5 ? "" : "  (above 2.5)");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::optional<Options> options = parse(argc, argv);
    if (!options) return 0;
    return run(*options);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
}
