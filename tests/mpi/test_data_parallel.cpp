// mapg::mpi (include/mapg/distributed/): the communicator and data-parallel training. The binary runs under
// mpiexec with 1 and with 2 ranks (tests/mpi/CMakeLists.txt); every test case is collective, so each rank runs
// the same cases in the same order. It instantiates one agent type, in both its forms (single-process, MPI).
#include "distributed/data_parallel_pendulum.hpp"

#include <mapg/distributed/communicator.hpp>
#include <mapg/distributed/data_parallel.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace {

using mapg::mpi::Communicator;

// MPI_COMM_WORLD for the whole binary: MPI starts with the first test that needs it and ends at exit.
const Communicator& world() {
  static const Communicator comm;
  return comm;
}

mapg::MapgConfig small_config() {
  mapg::MapgConfig config;
  config.actor_hidden = {32, 32};
  config.critic_hidden = {32, 32};
  config.batch_size = 32;
  config.replay_capacity = 10'000;
  config.normalize_observations = true;  // the statistics take every rank's observations
  return config;
}

const mapg::TrainConfig schedule{.steps = 300, .warmup_steps = 100};
constexpr std::uint64_t seed = 7;

template <class A, class B>
bool same_bits(const A& a, const B& b) {
  return static_cast<std::size_t>(a.size()) == static_cast<std::size_t>(b.size()) && std::equal(a.data(), a.data() + a.size(), b.data(), [](auto x, auto y) {
           return std::bit_cast<std::uint32_t>(x) == std::bit_cast<std::uint32_t>(y);
         });
}

}  // namespace

TEST_CASE("mpi: one rank trains bit for bit as the single process does", "[mpi]") {
  world();  // starts MPI
  const Communicator self(MPI_COMM_SELF);  // one rank, whichever the world's size
  INFO("seed " << seed << ", " << schedule.steps << " steps");
  auto parallel = distributed::train_pendulum(self, small_config(), schedule, seed);

  mapg::Rng rng(seed);
  mapg::Pendulum<float> env;
  distributed::Agent plain(env, small_config(), rng);
  mapg::train(env, plain, schedule, rng);

  REQUIRE(plain.updates() == schedule.steps - schedule.warmup_steps);
  CHECK(parallel.updates() == plain.updates());
  CHECK(same_bits(parallel.actor().parameters(), plain.actor().parameters()));
  CHECK(same_bits(parallel.target_actor().parameters(), plain.target_actor().parameters()));
  CHECK(same_bits(parallel.critic().parameters(), plain.critic().parameters()));
  CHECK(same_bits(parallel.target_critic().parameters(), plain.target_critic().parameters()));
  CHECK(same_bits(parallel.observation_normalizer().mean(), plain.observation_normalizer().mean()));
  CHECK(same_bits(parallel.observation_normalizer().std(), plain.observation_normalizer().std()));
  CHECK(mapg::mpi::parameter_hash(parallel) == mapg::mpi::parameter_hash(plain));
}

TEST_CASE("mpi: every rank ends with the same parameters", "[mpi]") {
  const Communicator& comm = world();
  INFO("rank " << comm.rank() << " of " << comm.size() << ", seed " << seed);
  auto agent = distributed::train_pendulum(comm, small_config(), schedule, seed);

  const std::vector<std::uint64_t> hashes = mapg::mpi::parameter_hashes(comm, agent);
  REQUIRE(hashes.size() == static_cast<std::size_t>(comm.size()));
  for (const std::uint64_t hash : hashes) CHECK(hash == hashes[0]);

  // ...from data of their own: each rank's last batch came from its own env, yet the statistics hold every rank's
  // observations (the prior's 0.01 besides).
  const double mine = agent.last_batch().reward.template cast<double>().sum();
  std::vector<double> rewards(static_cast<std::size_t>(comm.size()));
  comm.gather(std::span<const double>(&mine, 1), std::span<double>(rewards));
  for (std::size_t r = 1; r < rewards.size(); ++r) CHECK(rewards[r] != rewards[0]);
  CHECK(agent.observation_normalizer().count() ==
        Approx(static_cast<double>(comm.size() * schedule.steps) + mapg::ObservationNormalizer<float>::prior));
}

// The sync a program picks at run time (train under mpirun): alone it is LocalReplica, over mpi::Transport it is
// DataParallelSync, bit for bit.
TEST_CASE("mpi: a RuntimeReplica trains alone as LocalReplica and over mpi::Transport as DataParallelSync", "[mpi]") {
  using RuntimeAgent = mapg::Mapg<mapg::Pendulum<float>, 2, mapg::OrnsteinUhlenbeck, mapg::UniformHead,
                                  mapg::MapgNetworks<float>, mapg::RuntimeReplica>;
  const Communicator& comm = world();
  INFO("rank " << comm.rank() << " of " << comm.size() << ", seed " << seed);
  const auto train_runtime = [&](mapg::RuntimeReplica sync) {
    mapg::Rng rng(mapg::replica_seed(seed, sync.alone() ? 0 : comm.rank()));
    mapg::Pendulum<float> env;
    RuntimeAgent agent(env, small_config(), rng, mapg::OrnsteinUhlenbeck{}, {}, {}, sync);
    mapg::train(env, agent, schedule, rng);
    return agent;
  };

  auto alone = train_runtime(mapg::RuntimeReplica());
  CHECK(alone.sync().replicas() == 1);
  mapg::Rng rng(seed);
  mapg::Pendulum<float> env;
  distributed::Agent plain(env, small_config(), rng);
  mapg::train(env, plain, schedule, rng);
  CHECK(mapg::parameter_hash(alone) == mapg::parameter_hash(plain));
  CHECK(same_bits(alone.observation_normalizer().mean(), plain.observation_normalizer().mean()));

  mapg::mpi::Transport transport(comm);
  auto over_ranks = train_runtime(mapg::RuntimeReplica(transport));
  CHECK(over_ranks.sync().replicas() == comm.size());
  auto parallel = distributed::train_pendulum(comm, small_config(), schedule, seed);
  CHECK(mapg::parameter_hash(over_ranks) == mapg::mpi::parameter_hash(parallel));
  CHECK(same_bits(over_ranks.observation_normalizer().std(), parallel.observation_normalizer().std()));
}

TEST_CASE("mpi: the gradient average of two ranks is the hand-computed mean", "[mpi]") {
  const Communicator& comm = world();
  const mapg::mpi::DataParallelSync sync(comm);
  // Rank r hands in (r + 1) · base: the mean over N ranks is base · (N + 1) / 2 — for two ranks, 1.5 · base.
  const std::vector<float> base{2.0f, -4.0f, 0.5f, 16.0f, 0.0f};
  std::vector<float> gradient = base;
  for (float& g : gradient) g *= static_cast<float>(comm.rank() + 1);
  sync.average(std::span<float>(gradient));
  if (comm.size() == 2) {
    CHECK(gradient == std::vector<float>{3.0f, -6.0f, 0.75f, 24.0f, 0.0f});
  }
  for (std::size_t i = 0; i < base.size(); ++i) {
    CHECK(gradient[i] == Approx(base[i] * static_cast<float>(comm.size() + 1) / 2.0f));
  }
}

TEST_CASE("mpi: an update applies the mean of the ranks' own critic gradients", "[mpi]") {
  const Communicator& comm = world();
  INFO("rank " << comm.rank() << " of " << comm.size());
  auto agent = distributed::train_pendulum(comm, small_config(), schedule, seed);
  // The critic before one more update, and that update's own gradient on this rank's batch, by hand: the loss is
  // (1/B) Σ (Q(s, a) − y)² (critic_l2 = 0), so dL/dQ = 2 (Q − y) / B.
  mapg::Critic<float> before = agent.critic();
  mapg::Rng rng(mapg::mpi::rank_seed(seed + 1, comm.rank()));
  agent.update(rng);
  const auto& batch = agent.last_batch();
  before.zero_gradients();
  mapg::Matrix<float> residual = before.forward(batch.observation, batch.action) - agent.last_targets();
  residual *= 2.0f * (1.0f / static_cast<float>(batch.size()));
  before.backward(residual);

  const auto own = before.gradients();
  const auto n = static_cast<std::size_t>(own.size());
  std::vector<float> all(n * static_cast<std::size_t>(comm.size()));
  comm.gather(std::span<const float>(own.data(), n), std::span<float>(all));
  std::vector<float> mean(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    for (int r = 0; r < comm.size(); ++r) mean[i] += all[static_cast<std::size_t>(r) * n + i];
    if (comm.size() > 1) mean[i] /= static_cast<float>(comm.size());
  }
  const auto applied = agent.critic().gradients();  // the update leaves the averaged gradient in the buffer
  CHECK(same_bits(applied, mean));
  // With two ranks the mean is not this rank's own gradient: the ranks' batches differ.
  if (comm.size() > 1) CHECK_FALSE(same_bits(applied, own));
}

TEST_CASE("mpi: a rank whose gradient is not finite stops every rank", "[mpi]") {
  const Communicator& comm = world();
  const mapg::mpi::DataParallelSync sync(comm);
  std::vector<double> gradient(4, 1.0);
  if (comm.rank() == 0) gradient[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(sync.average(std::span<double>(gradient)), mapg::Error);  // on every rank: none is left waiting
}

TEST_CASE("mpi: the communicator's errors are mapg::Error naming the MPI call", "[mpi]") {
  const Communicator& comm = world();
  std::vector<float> values(3, 1.0f);
  try {
    comm.broadcast(std::span<float>(values), comm.size());  // no such root
    FAIL("MPI_Bcast from a root outside the communicator did not throw");
  } catch (const mapg::Error& error) {
    CHECK(error.where() == "MPI_Bcast");
    CHECK_THAT(error.what(), Catch::Contains("MPI_ERR_ROOT"));
  }
  std::vector<float> too_small(values.size() * static_cast<std::size_t>(comm.size()) - 1);
  CHECK_THROWS_WITH(comm.gather(std::span<const float>(values), std::span<float>(too_small)),
                    Catch::Contains("MPI_Allgather") && Catch::Contains("receive buffer"));
  const Communicator again;  // MPI is running: this one joins it, and leaves it running when it goes
  CHECK(again.size() == comm.size());
  CHECK(again.rank() == comm.rank());
}

TEST_CASE("mpi: rank seeds are baselines' seed + 1000000 * rank", "[mpi]") {
  CHECK(mapg::mpi::rank_seed(5, 0) == 5);
  CHECK(mapg::mpi::rank_seed(5, 3) == 3'000'005);
  CHECK_THROWS_AS(mapg::mpi::rank_seed(5, -1), mapg::Error);
}
