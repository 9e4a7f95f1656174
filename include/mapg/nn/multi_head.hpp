#pragma once
// The multi-head output of a MAPG actor: the last layer's `heads·act` rows hold M actions per sample,
// head m in rows [m·act, (m+1)·act). These helpers select a head per sample and route gradients back to it.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <span>

namespace mapg {

/// Layout of M stacked actions in a `(heads·act) x batch` output, with the per-sample selection and the
/// gradient mask of thesis §4.3: only the executed head's branch of the last layer receives the policy gradient.
class MultiHead {
public:
  MultiHead() = default;
  MultiHead(int heads, Index action_size) : heads_(heads), action_size_(action_size) {
    require(heads >= 1, "MultiHead", "head count must be at least 1", heads);
    require(action_size >= 1, "MultiHead", "action size must be at least 1", action_size);
  }

  [[nodiscard]] int heads() const noexcept { return heads_; }
  [[nodiscard]] Index action_size() const noexcept { return action_size_; }
  [[nodiscard]] Index output_size() const noexcept { return heads_ * action_size_; }

  /// selected.col(i) = head `head[i]` of stacked.col(i).
  template <class DerivedIn, class DerivedOut>
  void select(const Eigen::MatrixBase<DerivedIn>& stacked, std::span<const int> head,
              Eigen::MatrixBase<DerivedOut>& selected) const {
    check(stacked.rows(), stacked.cols(), head);
    for (Index i = 0; i < stacked.cols(); ++i) {
      selected.col(i) = stacked.col(i).segment(head[static_cast<std::size_t>(i)] * action_size_, action_size_);
    }
  }

  /// The masked output gradient: head `head[i]`'s rows of column i get `action_gradient.col(i)`; every other
  /// head's rows are exactly zero, so their last-layer weights get no gradient from sample i.
  template <class DerivedIn, class DerivedOut>
  void scatter(const Eigen::MatrixBase<DerivedIn>& action_gradient, std::span<const int> head,
               Eigen::MatrixBase<DerivedOut>& stacked_gradient) const {
    check(output_size(), action_gradient.cols(), head);
    stacked_gradient.setZero();
    for (Index i = 0; i < action_gradient.cols(); ++i) {
      stacked_gradient.col(i).segment(head[static_cast<std::size_t>(i)] * action_size_, action_size_) =
          action_gradient.col(i);
    }
  }

  /// The stacked output viewed as `act x (heads·batch)`: column i·heads + m is head m of sample i.
  /// A free reshape (column-major), used to evaluate the critic on all heads in one product (Eq. 4.2).
  template <class S>
  [[nodiscard]] ConstMatrixMap<S> as_actions(const Matrix<S>& stacked) const {
    return {stacked.data(), action_size_, stacked.cols() * heads_};
  }

private:
  void check(Index rows, Index cols, std::span<const int> head) const {
    if (rows != output_size()) fail("MultiHead", "stacked output has ", rows, " rows, expected ", output_size());
    if (static_cast<Index>(head.size()) != cols) {
      fail("MultiHead", "got ", head.size(), " head indices for a batch of ", cols);
    }
    for (const int h : head) {
      if (h < 0 || h >= heads_) fail("MultiHead", "head index ", h, " is outside [0, ", heads_, ")");
    }
  }

  int heads_ = 1;
  Index action_size_ = 1;
};

}  // namespace mapg
