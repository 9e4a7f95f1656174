#pragma once
// Scalar, matrix and vector aliases used throughout mapg.
// Batches are column-major `features x batch`: one column per sample.

#include <Eigen/Core>

#include <cstdint>

namespace mapg {

using Index = Eigen::Index;

/// A dynamic column-major matrix; batches store one sample per column.
template <class S>
using Matrix = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

/// A dynamic column vector (an observation, an action, a flat parameter buffer).
template <class S>
using Vector = Eigen::Matrix<S, Eigen::Dynamic, 1>;

/// A dynamic row vector (per-sample values of a batch: rewards, Q values).
template <class S>
using RowVector = Eigen::Matrix<S, 1, Eigen::Dynamic>;

/// Mutable and read-only views of a contiguous vector.
template <class S>
using VectorMap = Eigen::Map<Vector<S>>;
template <class S>
using ConstVectorMap = Eigen::Map<const Vector<S>>;

/// Mutable and read-only views of a contiguous column-major matrix.
template <class S>
using MatrixMap = Eigen::Map<Matrix<S>>;
template <class S>
using ConstMatrixMap = Eigen::Map<const Matrix<S>>;

}  // namespace mapg
