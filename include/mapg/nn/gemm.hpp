#pragma once
// Matrix products of the networks, `dst = lhs · rhs` and `dst += lhs · rhs`, that take Eigen's GEMM packing
// memory from a buffer the network holds instead of the heap, so that an update allocates nothing at any width.
//
// Why: Eigen's GEMM packs panels of both operands into two blocks of kc·mc and kc·nc scalars. It puts them on
// the stack up to EIGEN_STACK_ALLOCATION_LIMIT (128 KiB) and mallocs them above it — from 256-wide layers with
// batch 256 on. Whether glibc then hands out fresh pages (an mmap, or a heap top it trims back) depends on the
// process's malloc history; when it does, they fault in on first touch in every product of every update:
// 612 page faults and 1.2× the time of a 256-256 update with batch 256 here (docs/performance.md).
// A library must not tune the process's malloc or its users' Eigen macros, so it brings its own memory.
//
// Bit for bit the same as Eigen: a product that Eigen's own dispatch would run as a coefficient-based lazy
// product or as a matrix-vector product is left to Eigen; any other runs the same kernel
// (`general_matrix_matrix_product`) with the same blocking sizes on the same thread, only with the packing
// blocks in GemmScratch. tests/test_gemm.cpp compares the two on every operand form the networks use.

#include "mapg/core/error.hpp"
#include "mapg/core/types.hpp"

#include <Eigen/Core>

#include <type_traits>

// Eigen's GEMM internals used below (level3_blocking, computeProductBlockingSizes, blas_traits,
// general_matrix_matrix_product) are those of the 3.4 series; on any other Eigen the products go through
// Eigen's own operator*, correct but allocating above the stack limit.
#if EIGEN_VERSION_AT_LEAST(3, 4, 0) && !EIGEN_VERSION_AT_LEAST(3, 4, 90)
#define MAPG_OWN_GEMM_SCRATCH 1
#else
#define MAPG_OWN_GEMM_SCRATCH 0
#endif

namespace mapg::detail {

/// Packing memory for the products of one network (or one inference workspace). It grows to the largest
/// product it has served and then stays, so every product after the first of its shape allocates nothing.
/// It is scratch, not state: a copy starts empty and an assignment keeps the target's own memory, so copying
/// a network (a target network, an A3C worker's local copy) neither copies nor shares it.
template <class S>
class GemmScratch {
public:
  GemmScratch() = default;
  GemmScratch(const GemmScratch&) noexcept {}
  GemmScratch& operator=(const GemmScratch&) noexcept { return *this; }
  GemmScratch(GemmScratch&&) noexcept = default;
  GemmScratch& operator=(GemmScratch&&) noexcept = default;
  ~GemmScratch() = default;

  /// At least `size` scalars for the packed left operand, aligned as Eigen's kernels need (Eigen's own
  /// allocator, as for any Eigen vector).
  [[nodiscard]] S* lhs(Index size) { return grow(lhs_, size); }
  /// The same for the packed right operand.
  [[nodiscard]] S* rhs(Index size) { return grow(rhs_, size); }

  /// Scalars held, both blocks together (for tests and memory accounting).
  [[nodiscard]] Index capacity() const noexcept { return lhs_.size() + rhs_.size(); }

private:
  static S* grow(Vector<S>& block, Index size) {
    if (block.size() < size) block.resize(size);
    return block.data();
  }

  Vector<S> lhs_, rhs_;
};

#if MAPG_OWN_GEMM_SCRATCH
/// Eigen's blocking of one product (kc, mc, nc from its cache-size heuristic, exactly as
/// `gemm_blocking_space` computes them for a dynamic column-major product on one thread), with the two
/// packing blocks taken from `scratch` rather than the stack or the heap.
template <class S>
class ScratchBlocking : public Eigen::internal::level3_blocking<S, S> {
public:
  ScratchBlocking(Index rows, Index cols, Index depth, GemmScratch<S>& scratch) {
    this->m_mc = rows;
    this->m_nc = cols;
    this->m_kc = depth;
    Eigen::internal::computeProductBlockingSizes<S, S, 1>(this->m_kc, this->m_mc, this->m_nc, Index{1});
    this->m_blockA = scratch.lhs(this->m_kc * this->m_mc);
    this->m_blockB = scratch.rhs(this->m_kc * this->m_nc);
  }
};

// True when Eigen's product dispatch (generic_product_impl<..., GemmProduct>) would run dst ±= lhs · rhs
// through general_matrix_matrix_product: neither the small-size lazy product nor a matrix-vector product.
inline bool takes_gemm_kernel(Index rows, Index cols, Index depth) {
  const bool lazy = depth + rows + cols < EIGEN_GEMM_TO_COEFFBASED_THRESHOLD && depth > 0;
  const bool empty = rows == 0 || cols == 0 || depth == 0;
  const bool matrix_vector = rows == 1 || cols == 1;
  bool gemm = !lazy && !empty && !matrix_vector;
#ifdef EIGEN_HAS_OPENMP
  gemm = gemm && Eigen::nbThreads() == 1;  // Eigen would split the product among its OpenMP threads: let it
#endif
  return gemm;
}

// True when Eigen's product dispatch picks its GEMM implementation for these operand types at compile time. A
// product whose depth or size is 1 at compile time (an outer product of a row block, a matrix times a vector
// block) is one of Eigen's other kinds whatever the run-time sizes, and its operands may have strides the GEMM
// kernel does not take: it is left to Eigen.
template <class Lhs, class Rhs>
inline constexpr bool eigen_gemm_product =
    int(Eigen::internal::product_type<Lhs, Rhs>::ret) == int(Eigen::GemmProduct);

// dst += lhs · rhs through Eigen's GEMM kernel, packing into `scratch`. This is the GEMM branch of Eigen's
// generic_product_impl::scaleAndAddTo with alpha = 1, only the blocking type differs.
template <class Dst, class Lhs, class Rhs, class S>
void gemm_kernel_add(Dst& dst, const Lhs& a_lhs, const Rhs& a_rhs, GemmScratch<S>& scratch) {
  using LhsTraits = Eigen::internal::blas_traits<Lhs>;
  using RhsTraits = Eigen::internal::blas_traits<Rhs>;
  using ActualLhs = std::remove_cvref_t<typename LhsTraits::DirectLinearAccessType>;
  using ActualRhs = std::remove_cvref_t<typename RhsTraits::DirectLinearAccessType>;
  static_assert(!(std::remove_cvref_t<Dst>::Flags & Eigen::RowMajorBit), "mapg products write column-major");
  // An operand without direct access (an expression) is evaluated into a temporary here, as in Eigen.
  typename Eigen::internal::add_const_on_value_type<typename LhsTraits::DirectLinearAccessType>::type lhs =
      LhsTraits::extract(a_lhs);
  typename Eigen::internal::add_const_on_value_type<typename RhsTraits::DirectLinearAccessType>::type rhs =
      RhsTraits::extract(a_rhs);
  const S alpha = Eigen::internal::combine_scalar_factors(S(1), a_lhs, a_rhs);
  using Kernel = Eigen::internal::general_matrix_matrix_product<
      Index, S, (ActualLhs::Flags & Eigen::RowMajorBit) ? Eigen::RowMajor : Eigen::ColMajor,
      bool(LhsTraits::NeedToConjugate), S, (ActualRhs::Flags & Eigen::RowMajorBit) ? Eigen::RowMajor : Eigen::ColMajor,
      bool(RhsTraits::NeedToConjugate), Eigen::ColMajor, std::remove_cvref_t<Dst>::InnerStrideAtCompileTime>;
  ScratchBlocking<S> blocking(dst.rows(), dst.cols(), lhs.cols(), scratch);
  Kernel::run(dst.rows(), dst.cols(), lhs.cols(), &lhs.coeffRef(0, 0), lhs.outerStride(), &rhs.coeffRef(0, 0),
              rhs.outerStride(), &dst.coeffRef(0, 0), dst.innerStride(), dst.outerStride(), alpha, blocking, nullptr);
}
#endif

template <class Dst, class Lhs, class Rhs>
void check_product_shape(const Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  if (lhs.cols() != rhs.rows() || dst.rows() != lhs.rows() || dst.cols() != rhs.cols()) {
    fail("mapg product", dst.rows(), "x", dst.cols(), " = ", lhs.rows(), "x", lhs.cols(), " * ", rhs.rows(), "x",
         rhs.cols(), " does not fit");
  }
}

/// dst = lhs · rhs, like `dst.noalias() = lhs * rhs` with Eigen, bit for bit, but packing into `scratch`.
/// `dst` must already have the product's shape and must not alias an operand; operands are column-major
/// matrices, maps or blocks of them, or their transposes.
template <class Dst, class Lhs, class Rhs, class S>
void multiply(Dst&& dst, const Eigen::MatrixBase<Lhs>& lhs, const Eigen::MatrixBase<Rhs>& rhs,
              GemmScratch<S>& scratch) {
  check_product_shape(dst, lhs, rhs);
#if MAPG_OWN_GEMM_SCRATCH
  if constexpr (eigen_gemm_product<Lhs, Rhs>) {
    if (takes_gemm_kernel(dst.rows(), dst.cols(), lhs.cols())) {
      dst.setZero();  // as Eigen's evalTo does before its kernel accumulates
      gemm_kernel_add(dst, lhs.derived(), rhs.derived(), scratch);
      return;
    }
  }
#endif
  dst.noalias() = lhs * rhs;
}

/// dst += lhs · rhs, like `dst.noalias() += lhs * rhs` with Eigen, bit for bit, but packing into `scratch`.
template <class Dst, class Lhs, class Rhs, class S>
void multiply_add(Dst&& dst, const Eigen::MatrixBase<Lhs>& lhs, const Eigen::MatrixBase<Rhs>& rhs,
                  GemmScratch<S>& scratch) {
  check_product_shape(dst, lhs, rhs);
#if MAPG_OWN_GEMM_SCRATCH
  if constexpr (eigen_gemm_product<Lhs, Rhs>) {
    if (takes_gemm_kernel(dst.rows(), dst.cols(), lhs.cols())) {
      gemm_kernel_add(dst, lhs.derived(), rhs.derived(), scratch);
      return;
    }
  }
#endif
  dst.noalias() += lhs * rhs;
}

}  // namespace mapg::detail
