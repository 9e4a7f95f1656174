#pragma once
// The random inputs of the tests that check gradients against finite differences (test_nn.cpp, test_gaussian.cpp).

#include <mapg/core/random.hpp>
#include <mapg/core/types.hpp>

/// A rows × cols matrix of U(−bound, bound) entries drawn from `rng` in storage order.
inline mapg::Matrix<double> random_matrix(mapg::Index rows, mapg::Index cols, mapg::Rng& rng, double bound) {
  mapg::Matrix<double> m(rows, cols);
  for (mapg::Index i = 0; i < m.size(); ++i) m.data()[i] = mapg::uniform(rng, -bound, bound);
  return m;
}
