#pragma once
// Pictures of an evaluation episode, one per step, for `train --video-every` and `train --rollout … --rollout-video`
// (rollout --run DIR --video): the MuJoCo tasks through MuJoCo's renderer on headless EGL
// (mujoco/offscreen_renderer.hpp), the racing simulator from above (torcs/film.hpp). The pendulum is not filmed.
// The frames go to a FrameSink (common/frame_sink.hpp) at 1/dt frames per second.

#include "common/frame_sink.hpp"

#include <mapg/train/evaluate.hpp>

#ifdef MAPG_WITH_MUJOCO
#include "mujoco/offscreen_renderer.hpp"
#endif
#ifdef MAPG_WITH_TORCS
#include "torcs/film.hpp"
#endif

#include <filesystem>
#include <string>
#include <type_traits>

namespace mapg::examples {

/// A MuJoCo task (its model and its state after each step).
template <class Env>
concept MujocoFilmable = requires(const Env& e) {
  e.data().qpos();
  e.model();
  e.dt();
};

/// The racing simulator (its track, its car and the control period).
template <class Env>
concept RacingFilmable = requires(const Env& e) {
  e.simulation().track();
  e.simulation().car().state();
  e.config().rules.control_period;
};

/// What draws an Env's pictures: void for an env this program does not film. MuJoCo's renderer and the racing
/// film are compiled in where the programs link those envs (MAPG_WITH_MUJOCO, MAPG_WITH_TORCS).
template <class Env>
struct FilmCamera {
  using type = void;
};
#ifdef MAPG_WITH_MUJOCO
template <MujocoFilmable Env>
struct FilmCamera<Env> {
  using type = mujoco::OffscreenRenderer;
};
#endif
#ifdef MAPG_WITH_TORCS
template <RacingFilmable Env>
struct FilmCamera<Env> {
  using type = torcs::RaceFilm;
};
#endif

template <class Env>
inline constexpr bool filmable = !std::is_void_v<typename FilmCamera<Env>::type>;

/// Films the episodes of one env: `add(env, step, caption)` after each step draws the env's state with the caption
/// (on the racing simulator, with the car's speed, the distance raced and the lap under it) and hands the picture
/// to the sink; `finish()` ends the video. For an Env that `filmable` accepts.
template <class Env>
class EpisodeFilm {
  static_assert(filmable<Env>, "EpisodeFilm: this program films the MuJoCo tasks and the racing simulator only");
  using Camera = typename FilmCamera<Env>::type;
  static constexpr bool racing = RacingFilmable<Env>;

public:
  /// PNG files into `frames` and/or an H.264 video `video` (an empty path: none), at 1/dt frames per second.
  EpisodeFilm(const Env& env, const std::filesystem::path& frames, const std::filesystem::path& video)
      : camera_(camera_of(env)), sink_(frames, video, camera_.width(), camera_.height(), 1.0 / step_seconds(env)) {}

  /// Draws `env` after the evaluation step `step`.
  template <Scalar S>
  void add(const Env& env, const EvaluationStep<S>& step, const std::string& caption) {
    if constexpr (racing) {
      if (step.step == 0) camera_.new_episode();
      const auto& sim = env.simulation();
      sink_.add(camera_.draw(sim.car().state(), sim.speed() * 3.6, caption + "\n" + torcs::car_caption(sim)));
    } else {
      (void)step;
      sink_.add(camera_.render(env.data(), caption));
    }
  }

  [[nodiscard]] int frames() const noexcept { return sink_.count(); }
  /// Ends the video: mapg::Error if ffmpeg failed.
  void finish() { sink_.finish(); }

private:
  static Camera camera_of(const Env& env) {
    if constexpr (racing) {
      return Camera(env.simulation().track(), env.simulation().car().params());
    } else {
      return Camera(env.model());
    }
  }
  static double step_seconds(const Env& env) {
    if constexpr (racing) {
      return env.config().rules.control_period;
    } else {
      return env.dt();
    }
  }

  Camera camera_;
  FrameSink sink_;
};

}  // namespace mapg::examples
