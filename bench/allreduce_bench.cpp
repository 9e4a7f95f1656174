// allreduce_bench: what data-parallel training over MPI adds to one update (docs/distributed.md). For the networks
// of a shape and hidden widths it times the gradient averages of one MAPG/DDPG update — one
// mapg::mpi::DataParallelSync::average (MPI_Allreduce, then the division) on the actor's flat gradient buffer and
// one on the critic's — on every rank of the job, and rank 0 prints the median and the spread over repeats.
// Run it under mpirun: `mpirun -np 2 build/bench/allreduce_bench [--updates N] [--repeats R]` (2000 and 15 by
// default: N updates timed R times, after 200 untimed).

#include <mapg/agents/mapg_config.hpp>
#include <mapg/agents/mapg_networks.hpp>
#include <mapg/distributed/communicator.hpp>
#include <mapg/distributed/data_parallel.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <exception>
#include <span>
#include <utility>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using mapg::Index;

constexpr int warmup_updates = 200;
int updates_per_repeat = 2000;
int repeats = 15;
// Pendulum (3, 1) and HalfCheetah (17, 6); M heads of the actor's output.
constexpr std::array<std::pair<Index, Index>, 2> shapes{{{3, 1}, {17, 6}}};
constexpr std::array<Index, 2> widths{64, 256};
constexpr std::array<int, 2> head_counts{1, 10};

struct Case {
  Index observation, action, width;
  int heads;
};

// The parameter counts of the default networks (MapgNetworks<float>) of a case.
std::pair<Index, Index> parameter_counts(const Case& c) {
  mapg::MapgConfig config;
  config.actor_hidden = {c.width, c.width};
  config.critic_hidden = {c.width, c.width};
  mapg::Rng rng(1);
  const mapg::MapgNetworks<float> networks;
  const auto actor = networks.actor({c.observation, c.heads, c.action}, config, rng);
  const auto critic = networks.critic({c.observation, c.action}, config, rng);
  return {actor.parameter_count(), critic.parameter_count()};
}

// Microseconds per update of the gradient averages, one entry per repeat (every rank times its own).
std::vector<double> time_averages(const mapg::mpi::Communicator& comm, Index actor_size, Index critic_size) {
  const mapg::mpi::DataParallelSync sync(comm);
  std::vector<float> actor(static_cast<std::size_t>(actor_size), 1e-3f), critic(static_cast<std::size_t>(critic_size), 1e-3f);
  const auto update = [&] {
    sync.average(std::span<float>(critic));
    sync.average(std::span<float>(actor));
  };
  for (int i = 0; i < warmup_updates; ++i) update();
  std::vector<double> micros;
  for (int r = 0; r < repeats; ++r) {
    comm.barrier();
    const auto start = Clock::now();
    for (int i = 0; i < updates_per_repeat; ++i) update();
    micros.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() / updates_per_repeat);
  }
  return micros;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const mapg::mpi::Communicator comm(&argc, &argv);
    for (int i = 1; i < argc; ++i) {
      const std::string_view flag = argv[i];
      if ((flag == "--updates" || flag == "--repeats") && i + 1 < argc) {
        const int value = std::atoi(argv[++i]);
        if (value < 1) mapg::fail("allreduce_bench", flag, " takes a whole number >= 1 (got '", argv[i], "')");
        (flag == "--updates" ? updates_per_repeat : repeats) = value;
      } else {
        mapg::fail("allreduce_bench", "unknown argument '", flag, "'; the options are --updates N and --repeats R");
      }
    }
    if (comm.rank() == 0) {
      std::printf("allreduce_bench: %d ranks, float gradients, %d repeats of %d updates (after %d warm-up)\n",
                  comm.size(), repeats, updates_per_repeat, warmup_updates);
      std::printf("%-8s %-8s %5s %10s %10s %10s %12s %12s %12s\n", "shape", "widths", "M", "actor", "critic",
                  "bytes", "median_us", "min_us", "max_us");
    }
    for (const auto& [observation, action] : shapes) {
      for (const Index width : widths) {
        for (const int heads : head_counts) {
          const Case c{observation, action, width, heads};
          const auto [actor_size, critic_size] = parameter_counts(c);
          std::vector<double> micros = time_averages(comm, actor_size, critic_size);
          std::sort(micros.begin(), micros.end());
          // The slowest rank sets the pace: rank 0 reports the largest median over the ranks.
          double median = micros[micros.size() / 2];
          std::vector<double> medians(static_cast<std::size_t>(comm.size()));
          comm.gather(std::span<const double>(&median, 1), std::span<double>(medians));
          median = *std::max_element(medians.begin(), medians.end());
          if (comm.rank() == 0) {
            char shape[32], hidden[32];
            std::snprintf(shape, sizeof shape, "%ld,%ld", static_cast<long>(observation), static_cast<long>(action));
            std::snprintf(hidden, sizeof hidden, "%ld-%ld", static_cast<long>(width), static_cast<long>(width));
            std::printf("%-8s %-8s %5d %10ld %10ld %10ld %12.2f %12.2f %12.2f\n", shape, hidden, heads,
                        static_cast<long>(actor_size), static_cast<long>(critic_size),
                        static_cast<long>((actor_size + critic_size) * 4), median, micros.front(), micros.back());
          }
        }
      }
    }
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "allreduce_bench: %s\n", error.what());
    return 1;
  }
}
