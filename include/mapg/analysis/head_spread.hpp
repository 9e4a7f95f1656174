#pragma once
// Head spread: how far a MAPG actor's M proposals for one state lie apart — the standard deviation of the
// actions across heads (thesis §5.4, Figs. 5.3–5.4) and the relative deviation of their Q values (Eq. 5.1).

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <cmath>
#include <limits>

namespace mapg {

/// The spread of the M proposals at one state.
struct HeadSpread {
  Vector<double> action_std;     ///< per action dimension, the population σ across the M heads
  double mean_action_std = 0.0;  ///< the mean of action_std over the dimensions (the thesis's plotted σ)
  double q_relative_deviation = std::numeric_limits<double>::quiet_NaN();  ///< Eq. 5.1; NaN if mean |Q| is 0
};

/// σ across heads of an `act x M` proposal matrix (column m is head m), per dimension (population σ, 1/M).
template <class Derived>
Vector<double> action_std_across_heads(const Eigen::MatrixBase<Derived>& proposals) {
  require(proposals.cols() >= 1, "action_std_across_heads", "needs at least one head; columns", proposals.cols());
  const auto values = proposals.template cast<double>();
  const Vector<double> mean = values.rowwise().mean();
  return ((values.colwise() - mean).array().square().rowwise().mean()).sqrt().matrix();
}

/// Thesis Eq. 5.1: (max_m Q_m − min_m Q_m) / ((1/M) Σ_m |Q_m|). NaN when every Q is zero (no scale to relate to).
template <class Derived>
double relative_q_deviation(const Eigen::MatrixBase<Derived>& q) {
  require(q.size() >= 1, "relative_q_deviation", "needs at least one Q value; size", q.size());
  const auto values = q.template cast<double>();
  if (!values.allFinite()) fail("relative_q_deviation", "Q values must be finite, got ", values.transpose());
  const double scale = values.cwiseAbs().mean();
  if (scale == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return (values.maxCoeff() - values.minCoeff()) / scale;
}

/// An agent whose M proposals and their Q values can be measured: Mapg, Ddpg, Td3, Svg0 (not A3c).
template <class Agent, class Observation>
concept HeadSpreadMeasurable = requires(Agent& agent, const Observation& observation) {
  agent.proposals(observation);
  agent.head_values(observation);
};

/// Both measures for an agent's proposals and head values at `observation`.
template <class Agent, class Observation>
  requires HeadSpreadMeasurable<Agent, Observation>
HeadSpread measure_head_spread(Agent& agent, const Observation& observation) {
  HeadSpread spread;
  spread.action_std = action_std_across_heads(agent.proposals(observation));
  spread.mean_action_std = spread.action_std.mean();
  spread.q_relative_deviation = relative_q_deviation(agent.head_values(observation));
  return spread;
}

}  // namespace mapg
