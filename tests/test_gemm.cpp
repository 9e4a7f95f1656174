// The networks' products (nn/gemm.hpp) give exactly Eigen's results, bit for bit, for every operand form the
// networks use and for sizes on each side of Eigen's dispatch (lazy product, matrix-vector, GEMM kernel).

#include <mapg/nn/gemm.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <string>
#include <tuple>

namespace {

template <class S>
mapg::Matrix<S> random_matrix(mapg::Index rows, mapg::Index cols, unsigned seed) {
  // Deterministic values with full mantissas, so any change of summation order shows in the last bits.
  mapg::Matrix<S> m(rows, cols);
  unsigned state = seed * 2654435761u + 1u;
  for (mapg::Index i = 0; i < m.size(); ++i) {
    state = state * 1664525u + 1013904223u;
    m.data()[i] = static_cast<S>(static_cast<double>(state >> 8) / static_cast<double>(1u << 24) - 0.5);
  }
  return m;
}

template <class A, class B>
bool same_bits(const A& a, const B& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && a.cwiseEqual(b).all();
}

// (rows, cols, depth): a lazy product, matrix-vector products both ways, depth 1, the thesis's 64, and the
// wide shapes (256-256 with batch 256, the TD3 paper's 400-300 with batch 100, Humanoid's 376).
constexpr std::array<std::tuple<mapg::Index, mapg::Index, mapg::Index>, 10> shapes{{
    {3, 4, 5}, {1, 256, 64}, {64, 1, 17}, {256, 256, 1}, {64, 64, 64},
    {256, 256, 256}, {300, 100, 400}, {400, 100, 17}, {256, 256, 376}, {17, 256, 256},
}};

}  // namespace

TEMPLATE_TEST_CASE("products packed into a network's scratch are bit-identical to Eigen's", "[nn][gemm]", float,
                   double) {
  using S = TestType;
  using mapg::Matrix;
  mapg::detail::GemmScratch<S> scratch;
  unsigned seed = 1;
  for (const auto& [m, n, k] : shapes) {
    INFO("rows " << m << ", cols " << n << ", depth " << k);
    const Matrix<S> a = random_matrix<S>(m, k, seed++);
    const Matrix<S> b = random_matrix<S>(k, n, seed++);
    const Matrix<S> start = random_matrix<S>(m, n, seed++);

    // y = W x, with W a map into a flat buffer (the layers' weights).
    const mapg::ConstMatrixMap<S> w(a.data(), m, k);
    Matrix<S> expected(m, n), got(m, n);
    expected.noalias() = w * b;
    mapg::detail::multiply(got, w, b, scratch);
    CHECK(same_bits(got, expected));

    // δ_in = Wᵀ δ (backward to the layer's input).
    const Matrix<S> at = a.transpose();
    const mapg::ConstMatrixMap<S> wt(at.data(), k, m);
    expected.noalias() = wt.transpose() * b;
    mapg::detail::multiply(got, wt.transpose(), b, scratch);
    CHECK(same_bits(got, expected));

    // dW += δ xᵀ into a map (the gradient buffer).
    const Matrix<S> bt = b.transpose();
    Matrix<S> expected_sum = start, got_sum = start;
    expected_sum.noalias() += a * bt.transpose();
    mapg::detail::multiply_add(mapg::MatrixMap<S>(got_sum.data(), m, n), a, bt.transpose(), scratch);
    CHECK(same_bits(got_sum, expected_sum));

    // The critic's second layer: products into and out of column blocks of one wider matrix.
    Matrix<S> wide_expected = random_matrix<S>(m, n + 3, seed++);
    Matrix<S> wide_got = wide_expected;
    wide_expected.leftCols(n).noalias() += a * b;
    mapg::detail::multiply_add(wide_got.leftCols(n), a, b, scratch);
    CHECK(same_bits(wide_got, wide_expected));
    const Matrix<S> lhs_wide = random_matrix<S>(m, k + 2, seed++);
    expected.noalias() = lhs_wide.rightCols(k) * b;
    mapg::detail::multiply(got, lhs_wide.rightCols(k), b, scratch);
    CHECK(same_bits(got, expected));
  }
}

TEST_CASE("an outer product of a row block is left to Eigen and is exact", "[nn][gemm]") {
  // A row of a column-major matrix is a strided vector: Eigen runs (n x 1)(1 x m) as an outer product, whatever
  // the sizes, and the GEMM kernel must not see it (a user's critic input `heads.row(j)` is one).
  const mapg::Matrix<double> column = random_matrix<double>(64, 1, 5);
  const mapg::Matrix<double> heads = random_matrix<double>(3, 200, 6);
  mapg::detail::GemmScratch<double> scratch;
  mapg::Matrix<double> got(64, 200), want(64, 200);
  want.noalias() = column * heads.row(1);
  mapg::detail::multiply(got, column, heads.row(1), scratch);
  CHECK(got == want);
  want.noalias() += column * heads.row(2);
  mapg::detail::multiply_add(got, column, heads.row(2), scratch);
  CHECK(got == want);
}

TEST_CASE("a product's scratch grows once and is reused, and copies do not share it", "[nn][gemm]") {
  using mapg::Matrix;
  const Matrix<float> a = random_matrix<float>(256, 256, 1);
  const Matrix<float> b = random_matrix<float>(256, 256, 2);
  Matrix<float> c(256, 256);
  mapg::detail::GemmScratch<float> scratch;
  CHECK(scratch.capacity() == 0);
  mapg::detail::multiply(c, a, b, scratch);
  const mapg::Index capacity = scratch.capacity();
  CHECK(capacity > 0);
  mapg::detail::multiply(c, a, b, scratch);
  CHECK(scratch.capacity() == capacity);

  const mapg::detail::GemmScratch<float> copy = scratch;
  CHECK(copy.capacity() == 0);
  mapg::detail::GemmScratch<float> assigned;
  assigned = scratch;
  CHECK(assigned.capacity() == 0);
}

TEST_CASE("a product whose shapes do not fit throws mapg::Error", "[nn][gemm]") {
  mapg::Matrix<float> a(4, 3), b(2, 5), c(4, 5);
  a.setZero();
  b.setZero();
  mapg::detail::GemmScratch<float> scratch;
  CHECK_THROWS_AS(mapg::detail::multiply(c, a, b, scratch), mapg::Error);
}
