#pragma once
// ActionBox: the affine map between an env's action box [low, high] and the agents' normalised [-1, 1].
// Agents keep actions normalised inside (noise, replay, critic) and hand env-scale actions out.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <string>
#include <string_view>

namespace mapg {

/// Maps env actions to [-1, 1] per dimension and back: a = center + half_range ⊙ n.
template <class S>
class ActionBox {
public:
  ActionBox() = default;
  ActionBox(const Vector<S>& low, const Vector<S>& high, Index action_size, std::string_view env_name) {
    const std::string where = "ActionBox(" + std::string(env_name) + ")";
    if (low.size() != action_size || high.size() != action_size) {
      fail(where, "action bounds have sizes ", low.size(), "/", high.size(), ", the action has ", action_size);
    }
    if (!low.allFinite() || !high.allFinite() || !(low.array() < high.array()).all()) {
      fail(where, "action bounds must be finite with low < high; low = ", low.transpose(), ", high = ", high.transpose());
    }
    center_ = (high + low) / S(2);
    half_range_ = (high - low) / S(2);
    // A bound maps to ±1 up to the rounding of (a − center) / half_range, which grows with |center| / half_range
    // (a narrow box far from 0): a few ulps of the centre, in units of the half range.
    slack_ = (S(16) * Eigen::NumTraits<S>::epsilon()) *
             (S(1) + center_.array().abs() / half_range_.array()).matrix();
  }

  [[nodiscard]] Index size() const noexcept { return center_.size(); }

  /// Env-scale action for a normalised one (any Eigen expression of size()).
  template <class Derived>
  [[nodiscard]] auto to_env(const Eigen::MatrixBase<Derived>& normalized) const {
    return center_ + half_range_.cwiseProduct(normalized);
  }

  /// Every column of a normalised `act x n` matrix to env scale, into `out`.
  template <class DerivedIn, class DerivedOut>
  void columns_to_env(const Eigen::MatrixBase<DerivedIn>& normalized, Eigen::MatrixBase<DerivedOut>& out) const {
    out = ((normalized.array().colwise() * half_range_.array()).colwise() + center_.array()).matrix();
  }

  /// The normalised action for an env-scale one, in [-1, 1]; throws unless it lies in the box and is finite. An
  /// action on a bound, or one the agent handed out (to_env of a value in [-1, 1]), maps back to within rounding
  /// of ±1, and that rounding is taken off: the result is exactly within [-1, 1], as the replay requires.
  template <class Derived>
  void to_normalized(const Eigen::MatrixBase<Derived>& action, Vector<S>& out, std::string_view where) const {
    if (action.size() != size()) fail(std::string(where), "action has ", action.size(), " entries, the env takes ", size());
    out = (action - center_).cwiseQuotient(half_range_);
    if (!(out.array().abs() <= S(1) + slack_.array()).all()) {  // also catches NaN
      fail(std::string(where), "action is outside the env's bounds or not finite (normalised: ", out.transpose(), ")");
    }
    out = out.cwiseMax(S(-1)).cwiseMin(S(1));
  }

private:
  Vector<S> center_, half_range_;
  Vector<S> slack_;  // per dimension: how far past ±1 rounding can take a bound (normalised units)
};

}  // namespace mapg
