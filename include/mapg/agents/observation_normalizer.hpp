#pragma once
// ObservationNormalizer: the running observation statistics of OpenAI baselines' 2018 DDPG. Every stored
// observation updates a running mean and standard deviation; the networks see (obs − mean)/std clipped to ±clip.

#include "mapg/concepts.hpp"
#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"
#include "mapg/nn/archive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace mapg {

/// The running mean and standard deviation of a stream of observations, per component, and the normalisation
/// they define. The sums start as baselines' RunningMeanStd starts them: a count and a sum of squares of
/// `prior`, a sum of 0, so an empty normaliser has mean 0 and std 1. The variance is floored at `variance_floor`
/// (std ≥ 0.1), so a constant component is not divided by zero. Sums are kept in double.
template <Scalar S>
class ObservationNormalizer {
public:
  static constexpr double prior = 1e-2;
  static constexpr double variance_floor = 1e-2;

  ObservationNormalizer() = default;

  /// Statistics of `size` components; normalized values are clipped to [−clip, clip].
  ObservationNormalizer(Index size, double clip)
      : clip_(checked_clip(clip)),
        sum_(Vector<double>::Zero(checked_size(size))),
        sum_squares_(Vector<double>::Constant(size, prior)),
        mean_(Vector<S>::Zero(size)),
        inverse_std_(Vector<S>::Ones(size)) {}

  [[nodiscard]] Index size() const noexcept { return sum_.size(); }
  [[nodiscard]] double clip() const noexcept { return clip_; }
  [[nodiscard]] double count() const noexcept { return count_; }
  /// The current mean and standard deviation, per component.
  [[nodiscard]] const Vector<S>& mean() const noexcept { return mean_; }
  [[nodiscard]] Vector<S> std() const { return inverse_std_.cwiseInverse(); }

  /// Adds one observation to the statistics. The caller has checked its size and that it is finite.
  template <class Derived>
  void update(const Eigen::MatrixBase<Derived>& observation) {
    for (Index i = 0; i < size(); ++i) {
      const double x = static_cast<double>(observation(i));
      sum_[i] += x;
      sum_squares_[i] += x * x;
    }
    count_ += 1;
    refresh();
  }

  /// (x − mean)/std clipped to ±clip, in place, for every column of x (`size() x n`).
  template <class Derived>
  void normalize(Eigen::MatrixBase<Derived>& x) const {
    const S bound = static_cast<S>(clip_);
    for (Index j = 0; j < x.cols(); ++j) {
      x.col(j) = ((x.col(j) - mean_).cwiseProduct(inverse_std_)).cwiseMax(-bound).cwiseMin(bound);
    }
  }

  /// The sums as checkpoint fields `name.sum`, `name.sum_squares`, `name.count` (train/checkpoint.hpp); a reader
  /// refuses sums that are not finite, a negative sum of squares, a count below the prior's or not finite, and sums
  /// whose mean S cannot hold or whose variance is not finite (a sum near double's limit over a small count), which
  /// would make normalised observations infinite or NaN.
  template <class Archive>
  void checkpoint_fields(Archive& archive, const std::string& name) {
    Vector<double> sum = sum_, sum_squares = sum_squares_;
    Vector<double> count = Vector<double>::Constant(1, count_);
    archive.field(name + ".sum", sum);
    archive.field(name + ".sum_squares", sum_squares);
    archive.field(name + ".count", count);
    detail::check_finite(archive, name + ".sum", sum);
    detail::check_finite(archive, name + ".sum_squares", sum_squares);
    detail::check_entries(archive, name + ".sum_squares", sum_squares, [](double x) { return x >= 0; },
                          "but a sum of squares is never negative");
    detail::check_field(archive, std::isfinite(count[0]) && count[0] >= prior, name + ".count", "is ", count[0],
                        "; a count of observations starts at the prior's ", prior, " and is finite");
    if constexpr (Archive::reading) {
      for (Index i = 0; i < sum.size(); ++i) {
        const auto [mean, variance] = moments(sum[i], sum_squares[i], count[0]);
        constexpr auto largest = static_cast<double>(std::numeric_limits<S>::max());
        // A comparison that NaN fails too. 1/std is at most 1/sqrt(variance_floor) and S holds it.
        detail::check_field(archive, std::abs(mean) <= largest && std::isfinite(variance), name + ".sum", "and '",
                            name, ".sum_squares' give component ", i, " a mean of ", mean, " and a variance of ",
                            variance, " over a count of ", count[0],
                            ": the mean must be finite in the agent's scalar type and the variance finite");
      }
    }
    if (!detail::archive_applies(archive)) return;
    sum_ = sum;
    sum_squares_ = sum_squares;
    count_ = count[0];
    refresh();
  }

private:
  // The constructor's checks, run before anything is allocated (a negative size would reach Eigen's assertion).
  static Index checked_size(Index size) {
    require(size > 0, "ObservationNormalizer", "size must be positive", size);
    return size;
  }
  static double checked_clip(double clip) {
    require(clip > 0, "ObservationNormalizer", "clip must be positive", clip);
    return clip;
  }

  // The mean and the variance (floored) of one component from its sums.
  static std::pair<double, double> moments(double sum, double sum_squares, double count) {
    const double mean = sum / count;
    return {mean, std::max(sum_squares / count - mean * mean, variance_floor)};
  }

  // The mean and 1/std from the sums, component by component (no allocation: update runs every env step).
  void refresh() {
    for (Index i = 0; i < size(); ++i) {
      const auto [mean, variance] = moments(sum_[i], sum_squares_[i], count_);
      mean_[i] = static_cast<S>(mean);
      inverse_std_[i] = static_cast<S>(1 / std::sqrt(variance));
    }
  }

  double clip_ = 5;
  Vector<double> sum_, sum_squares_;
  double count_ = prior;
  Vector<S> mean_, inverse_std_;
};

}  // namespace mapg
