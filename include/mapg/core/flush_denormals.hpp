#pragma once
// FlushDenormals: while one lives, the calling thread's floating-point unit treats denormal (subnormal) numbers as
// zero, in its inputs and its results. An arithmetic operation on a denormal can cost a hundred times a normal one,
// and training makes them: weight decay and Adam's moments drive unused weights and their statistics towards zero.
// With critic L2, DDPG with one update per step trained the pendulum at 950 steps/s without this and 3300 with it.
// TensorFlow's CPU threads, which the thesis's baselines code ran on, flush denormals too.

#if defined(__SSE__) || defined(__x86_64__) || defined(_M_X64)
#include <xmmintrin.h>
#define MAPG_HAS_MXCSR 1
#else
#define MAPG_HAS_MXCSR 0
#endif

namespace mapg {

/// Sets flush-to-zero and denormals-are-zero for the calling thread on construction and restores the previous
/// mode on destruction (x86's MXCSR; elsewhere it does nothing). mapg::train and each A3C worker hold one.
class FlushDenormals {
public:
  FlushDenormals() noexcept {
#if MAPG_HAS_MXCSR
    saved_ = _mm_getcsr();
    _mm_setcsr(saved_ | flush_to_zero | denormals_are_zero);
#endif
  }
  ~FlushDenormals() {
#if MAPG_HAS_MXCSR
    _mm_setcsr(saved_);
#endif
  }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

  /// Whether the calling thread flushes denormals now.
  [[nodiscard]] static bool active() noexcept {
#if MAPG_HAS_MXCSR
    return (_mm_getcsr() & (flush_to_zero | denormals_are_zero)) == (flush_to_zero | denormals_are_zero);
#else
    return false;
#endif
  }

private:
  static constexpr unsigned flush_to_zero = 0x8000;       // MXCSR.FZ: denormal results become zero
  static constexpr unsigned denormals_are_zero = 0x0040;  // MXCSR.DAZ: denormal inputs are read as zero
  unsigned saved_ = 0;
};

}  // namespace mapg
