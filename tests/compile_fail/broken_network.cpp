// Compile-fail test: a network factory whose actor has no `backward`, given to mapg::Mapg as its Networks.
// Built by tests/cmake/checks.cmake twice. As it stands it must NOT compile, and the diagnostic must name the
// factory concept, the Network concept and the missing expression. With MAPG_COMPILE_FAIL_CONTROL defined the
// actor gets its `backward` and the file must compile: the failure comes from that member alone.
//
// What a user sees, GCC 12 (abridged):
//   error: template constraint failure for 'template<class E, int M, class N, class TrainSampler, class Networks>
//          requires (Env<E>) && (Noise<N>) && (Sampler<TrainSampler>) &&
//          (ActorCriticNetworks<Networks, mapg::MapgConfig>) class mapg::Mapg'
//   note: constraints not satisfied
//   concepts.hpp:   required for the satisfaction of 'Network<typename F::Actor>' [with F = <unnamed>::Networks]
//   concepts.hpp:   required for the satisfaction of 'ActorCriticNetworks<Networks, mapg::MapgConfig>'
//   concepts.hpp:   in requirements with 'N& net', ... [with N = <unnamed>::LinearActor]
//   concepts.hpp: note: the required expression 'net.backward(batch)' is invalid
//
// Every MAPG_EXPECT_ERROR line below is a regular expression that the compiler's output must match.
// MAPG_EXPECT_ERROR: ActorCriticNetworks
// MAPG_EXPECT_ERROR: Network<
// MAPG_EXPECT_ERROR: net\.backward\(batch\)

#include <mapg/agents/mapg.hpp>
#include <mapg/envs/pendulum.hpp>

namespace {

// A linear actor y = W x, one flat buffer; everything a Network needs except `backward` (unless the control).
struct LinearActor {
  using Scalar = float;
  struct Workspace {
    mapg::Matrix<float> y;
  };

  mapg::Index inputs = 0, outputs = 0;
  mapg::Vector<float> parameters_, gradients_;
  mapg::Matrix<float> x_, y_, dx_;

  mapg::Index input_size() const { return inputs; }
  mapg::Index output_size() const { return outputs; }
  mapg::Index parameter_count() const { return parameters_.size(); }
  mapg::VectorMap<float> parameters() { return {parameters_.data(), parameters_.size()}; }
  mapg::VectorMap<float> gradients() { return {gradients_.data(), gradients_.size()}; }
  void zero_gradients() { gradients_.setZero(); }
  mapg::ConstMatrixMap<float> weights() const { return {parameters_.data(), outputs, inputs}; }
  const mapg::Matrix<float>& forward(const mapg::Matrix<float>& x) {
    x_ = x;
    y_ = weights() * x;
    return y_;
  }
  const mapg::Matrix<float>& predict(const mapg::Matrix<float>& x, Workspace& ws) const {
    ws.y = weights() * x;
    return ws.y;
  }
#ifdef MAPG_COMPILE_FAIL_CONTROL
  const mapg::Matrix<float>& backward(const mapg::Matrix<float>& dy) {
    mapg::MatrixMap<float>(gradients_.data(), outputs, inputs) += dy * x_.transpose();
    dx_ = weights().transpose() * dy;
    return dx_;
  }
#endif
};

// The default critic with the linear actor.
struct Networks : mapg::MapgNetworks<float> {
  using Actor = LinearActor;
  Actor actor(const mapg::ActorShape& shape, const mapg::MapgConfig&, mapg::Rng&) const {
    const mapg::Index count = shape.output() * shape.input;
    return {shape.input, shape.output(), mapg::Vector<float>::Zero(count), mapg::Vector<float>::Zero(count), {}, {}, {}};
  }
};

}  // namespace

int main() {
  mapg::Pendulum<float> env;
  mapg::Rng rng(1);
  mapg::Mapg<mapg::Pendulum<float>, 2, mapg::OrnsteinUhlenbeck, mapg::UniformHead, Networks> agent(
      env, mapg::MapgConfig{}, rng);
  (void)agent;
}
