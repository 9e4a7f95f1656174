// Compile-fail test: a type without `step` passed where a mapg::Env is required.
// Built by tests/cmake/checks.cmake twice. As it stands it must NOT compile, and the diagnostic must name
// the Env concept and the missing expression (not a page of Eigen errors). With MAPG_COMPILE_FAIL_CONTROL
// defined the type gets its `step` and the file must compile: the failure comes from that member alone.
//
// What a user sees, GCC 12 (abridged):
//   error: static assertion failed
//   note: constraints not satisfied
//   concepts.hpp:   required by the constraints of 'template<class E> concept mapg::Env'
//   concepts.hpp: note: the required expression 'env.step(action)' is invalid
//   error: no matching function for call to 'use({anonymous}::Broken&)'
//   note: candidate: 'template<class E>  requires  Env<E> void {anonymous}::use(E&)'
//   note: constraints not satisfied
//   concepts.hpp:   required for the satisfaction of 'Env<E>' [with E = <unnamed>::Broken]
//   concepts.hpp: note: the required expression 'env.step(action)' is invalid
//
// Clang 14:
//   error: static_assert failed
//   note: because '(anonymous namespace)::Broken' does not satisfy 'Env'
//   note: because 'env.step(action)' would be invalid: no member named 'step' in '(anonymous namespace)::Broken'
//   error: no matching function for call to 'use'
//   note: candidate template ignored: constraints not satisfied [with E = (anonymous namespace)::Broken]
//
// Every MAPG_EXPECT_ERROR line below is a regular expression that the compiler's output must match.
// MAPG_EXPECT_ERROR: concept mapg::Env|does not satisfy .Env.
// MAPG_EXPECT_ERROR: env\.step\(action\)

#include <mapg/concepts.hpp>

#include <string_view>

namespace {

// Everything an Env needs except `step` (unless this is the control build).
struct Broken {
  using Scalar = float;

  [[nodiscard]] std::string_view name() const { return "broken"; }
  [[nodiscard]] mapg::Index observation_size() const { return 3; }
  [[nodiscard]] mapg::Index action_size() const { return 1; }
  [[nodiscard]] const mapg::Vector<float>& action_low() const { return low_; }
  [[nodiscard]] const mapg::Vector<float>& action_high() const { return high_; }
  mapg::Vector<float> reset(mapg::Rng& /*rng*/) { return mapg::Vector<float>::Zero(3); }
#ifdef MAPG_COMPILE_FAIL_CONTROL
  mapg::Step<float> step(const mapg::Vector<float>& /*action*/) {
    return {mapg::Vector<float>::Zero(3), 0.0f, false, false};
  }
#endif

  mapg::Vector<float> low_ = mapg::Vector<float>::Constant(1, -1.0f);
  mapg::Vector<float> high_ = mapg::Vector<float>::Constant(1, 1.0f);
};

// Stands for any mapg class template or function that takes an environment.
template <mapg::Env E>
void use(E& env) {
  (void)env.name();
}

}  // namespace

static_assert(mapg::Env<Broken>);

int main() {
  Broken env;
  use(env);
}
