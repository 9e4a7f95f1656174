#pragma once
// The experience replay memory (thesis §2.8.1, Algorithm 1): a fixed-capacity ring of transitions
// (s, a, j, r, s', terminated) stored as structure of arrays, from which uniform batches are drawn.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/random.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

namespace mapg {

/// A preallocated ring buffer of transitions; when full, a push overwrites the oldest one.
/// `push` one transition per env step, then `sample(batch, B, rng)` into a reused Batch for each update.
///
/// Each field is one array with a column (or entry) per slot, so a batch is a gather of columns.
/// Transitions are addressed by age: index 0 is the oldest stored, `size() − 1` the newest. The executed
/// head j is kept with each transition because MAPG's actor update flows only through that head (§4.3).
///
/// Memory: the arrays for all `capacity` transitions are allocated at construction, `bytes_for(capacity, obs,
/// act)` = capacity · ((2·obs + act + 1) · sizeof(S) + 1 + sizeof(int)) bytes (both observations, the action
/// and the reward in S, a byte for `terminated`, an int for the head): 3085 B a transition for Humanoid (376
/// observations, 17 actions) in float, so 3.09 GB for the default 1M, 37 MB for Pendulum. Nothing is zeroed
/// but the two small per-slot arrays, so on Linux (and any OS that backs pages when first written) the resident
/// memory grows as the ring fills, while pushes never allocate or copy the ring; the address space is reserved
/// at once, so a capacity the machine cannot hold under strict overcommit or a `ulimit -v` fails at
/// construction (mapg::Error naming the capacity and the bytes), not hours into a run. `bytes()` tells what a
/// buffer reserved.
template <Scalar S>
class ReplayBuffer {
public:
  using Scalar = S;

  /// The bytes a buffer of `capacity` transitions of these sizes allocates (see the class comment).
  [[nodiscard]] static constexpr std::size_t bytes_for(Index capacity, Index observation_size,
                                                       Index action_size) noexcept {
    const auto per_transition = static_cast<std::size_t>(2 * observation_size + action_size + 1) * sizeof(S) +
                                sizeof(std::uint8_t) + sizeof(int);
    return static_cast<std::size_t>(capacity) * per_transition;
  }

  /// A batch of transitions, one column (or entry) per sample. `continuation` is 1 − terminated: a
  /// truncated (time-limit) transition keeps 1 and still bootstraps in the critic target (Eq. 4.2).
  struct Batch {
    Matrix<S> observation;       ///< (observation_size x B)
    Matrix<S> action;            ///< (action_size x B), the executed action including noise
    Matrix<S> next_observation;  ///< (observation_size x B)
    RowVector<S> reward;         ///< (1 x B)
    RowVector<S> continuation;   ///< (1 x B), 0 where the episode terminated, else 1
    std::vector<int> head;       ///< (B), the executed head j

    [[nodiscard]] Index size() const noexcept { return reward.size(); }
  };

  ReplayBuffer(Index capacity, Index observation_size, Index action_size)
      : capacity_(capacity), observation_size_(observation_size), action_size_(action_size) {
    require(capacity > 0, "ReplayBuffer.capacity", "must be > 0", capacity);
    require(observation_size > 0, "ReplayBuffer.observation_size", "must be > 0", observation_size);
    require(action_size > 0, "ReplayBuffer.action_size", "must be > 0", action_size);
    try {
      observation_.resize(observation_size, capacity);
      action_.resize(action_size, capacity);
      next_observation_.resize(observation_size, capacity);
      reward_.resize(capacity);
      terminated_.resize(static_cast<std::size_t>(capacity));
      head_.resize(static_cast<std::size_t>(capacity));
    } catch (const std::bad_alloc&) {
      fail("ReplayBuffer.capacity", "not enough memory for ", capacity, " transitions (",
           bytes_for(capacity, observation_size, action_size), " bytes)");
    }
  }

  /// Throws what push would throw for this transition, and changes nothing: sizes must match and values be
  /// finite, since a NaN in the memory would poison every batch that draws it.
  void check(const Eigen::Ref<const Vector<S>>& observation, const Eigen::Ref<const Vector<S>>& action, int head,
             S reward, const Eigen::Ref<const Vector<S>>& next_observation) const {
    check_vector(observation, observation_size_, "observation");
    check_vector(action, action_size_, "action");
    check_vector(next_observation, observation_size_, "next_observation");
    require(std::isfinite(static_cast<double>(reward)), "ReplayBuffer::push", "reward must be finite", reward);
    require(head >= 0, "ReplayBuffer::push", "head must be >= 0", head);
  }

  /// Stores one transition, overwriting the oldest when full; refuses one that check() refuses.
  void push(const Eigen::Ref<const Vector<S>>& observation, const Eigen::Ref<const Vector<S>>& action, int head,
            S reward, const Eigen::Ref<const Vector<S>>& next_observation, bool terminated) {
    check(observation, action, head, reward, next_observation);
    observation_.col(next_) = observation;
    action_.col(next_) = action;
    next_observation_.col(next_) = next_observation;
    reward_[next_] = reward;
    terminated_[static_cast<std::size_t>(next_)] = terminated ? 1 : 0;
    head_[static_cast<std::size_t>(next_)] = head;
    next_ = next_ + 1 == capacity_ ? 0 : next_ + 1;
    if (size_ < capacity_) ++size_;
  }

  [[nodiscard]] Index size() const noexcept { return size_; }
  [[nodiscard]] Index capacity() const noexcept { return capacity_; }
  [[nodiscard]] Index observation_size() const noexcept { return observation_size_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == capacity_; }
  /// The bytes this buffer allocated for its transitions: `bytes_for(capacity(), observation_size(), action_size())`.
  [[nodiscard]] std::size_t bytes() const noexcept { return bytes_for(capacity_, observation_size_, action_size_); }

  /// Forgets every transition; the storage stays allocated.
  void clear() noexcept {
    size_ = 0;
    next_ = 0;
  }

  /// Fills `batch` with `batch_size` transitions drawn uniformly with replacement from the stored ones.
  /// It is `gather` with indices uniform_index(rng, size()) drawn in order; `batch` is resized only when
  /// its size differs, so repeated calls with one batch size do not allocate.
  void sample(Batch& batch, Index batch_size, Rng& rng) const {
    require(batch_size > 0, "ReplayBuffer::sample", "batch_size must be > 0", batch_size);
    if (size_ == 0) fail("ReplayBuffer::sample", "the buffer is empty; push transitions before sampling");
    prepare(batch, batch_size);
    for (Index b = 0; b < batch_size; ++b) {
      copy(batch, b, static_cast<Index>(uniform_index(rng, static_cast<std::uint64_t>(size_))));
    }
  }

  /// Fills `batch` with the transitions at the given ages (0 = oldest); every index must be < size().
  void gather(Batch& batch, std::span<const Index> indices) const {
    for (const Index i : indices) {
      if (i < 0 || i >= size_) fail("ReplayBuffer::gather", "index ", i, " is outside [0, ", size_, ")");
    }
    const auto batch_size = static_cast<Index>(indices.size());
    prepare(batch, batch_size);
    for (Index b = 0; b < batch_size; ++b) copy(batch, b, indices[static_cast<std::size_t>(b)]);
  }

private:
  void check_vector(const Eigen::Ref<const Vector<S>>& v, Index expected, const char* field) const {
    if (v.size() != expected) {
      fail("ReplayBuffer::push", field, " has size ", v.size(), ", expected ", expected);
    }
    if (!v.allFinite()) fail("ReplayBuffer::push", field, " is not finite");
  }

  // Resizing an Eigen matrix or std::vector to its current size keeps its storage; the explicit test
  // makes the no-allocation promise visible rather than relying on that.
  void prepare(Batch& batch, Index batch_size) const {
    if (batch.observation.rows() != observation_size_ || batch.observation.cols() != batch_size) {
      batch.observation.resize(observation_size_, batch_size);
    }
    if (batch.action.rows() != action_size_ || batch.action.cols() != batch_size) {
      batch.action.resize(action_size_, batch_size);
    }
    if (batch.next_observation.rows() != observation_size_ || batch.next_observation.cols() != batch_size) {
      batch.next_observation.resize(observation_size_, batch_size);
    }
    if (batch.reward.size() != batch_size) batch.reward.resize(batch_size);
    if (batch.continuation.size() != batch_size) batch.continuation.resize(batch_size);
    const auto heads = static_cast<std::size_t>(batch_size);
    if (batch.head.size() != heads) batch.head.resize(heads);
  }

  // Age 0 is the oldest: slot 0 until the ring first wraps, then the slot the next push will overwrite.
  [[nodiscard]] Index slot(Index age) const noexcept {
    const Index oldest = size_ < capacity_ ? 0 : next_;
    const Index s = oldest + age;
    return s >= capacity_ ? s - capacity_ : s;
  }

  void copy(Batch& batch, Index b, Index age) const {
    const Index s = slot(age);
    const auto ss = static_cast<std::size_t>(s);
    batch.observation.col(b) = observation_.col(s);
    batch.action.col(b) = action_.col(s);
    batch.next_observation.col(b) = next_observation_.col(s);
    batch.reward[b] = reward_[s];
    batch.continuation[b] = terminated_[ss] ? S(0) : S(1);
    batch.head[static_cast<std::size_t>(b)] = head_[ss];
  }

  Index capacity_;
  Index observation_size_;
  Index action_size_;
  Matrix<S> observation_;       // (observation_size x capacity)
  Matrix<S> action_;            // (action_size x capacity)
  Matrix<S> next_observation_;  // (observation_size x capacity)
  RowVector<S> reward_;         // (1 x capacity)
  std::vector<std::uint8_t> terminated_;  // (capacity)
  std::vector<int> head_;                  // (capacity)
  Index next_ = 0;  // the slot the next push writes
  Index size_ = 0;
};

}  // namespace mapg
