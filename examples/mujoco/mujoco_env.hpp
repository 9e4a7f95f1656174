#pragma once
// The MuJoCo adapter: owns mjModel/mjData safely, steps frame_skip physics steps per action, exposes the
// state as Eigen maps with their shapes, and turns a task description (hopper.hpp, ...) into a mapg::Env.
//
// Layering: one `Model` (immutable, shared through std::shared_ptr<const Model>) and one `Data` per env,
// so N envs on N threads share one model (MuJoCo's documented multi-threading pattern: mjModel is only
// read by the API, each thread writes only its own mjData). The core (include/mapg) never sees MuJoCo.
//
// Errors. MuJoCo's default error handler prints, waits for Enter and calls exit(1). `install_handlers()`
// (called by Model::load before any model exists) replaces it with one that throws mapg::Error, and records
// warnings instead of printing them. Throwing from mju_user_error unwinds through MuJoCo's C frames: that
// is well defined with GCC/Clang on Linux (C code is built with unwind tables there), the handler never
// returns (MuJoCo requires that), and the Data that was being stepped is marked broken, so the env refuses
// to continue until reset(). Loading errors never reach the handler: mj_loadXML returns NULL with its own
// message, which Model::load puts into the mapg::Error together with the path.

#include <mapg/concepts.hpp>
#include <mapg/core/error.hpp>
#include <mapg/core/random.hpp>
#include <mapg/core/settings.hpp>
#include <mapg/core/step.hpp>
#include <mapg/core/types.hpp>
#include <mapg/envs/checked_env.hpp>
#include <mapg/envs/time_limit.hpp>

#include <mujoco/mujoco.h>

#include <array>
#include <atomic>
#include <cmath>
#include <concepts>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

#ifndef MAPG_MUJOCO_MODEL_DIR
#define MAPG_MUJOCO_MODEL_DIR "examples/mujoco/models"
#endif

namespace mapg::mujoco {

/// Where the task headers look for their MJCF files unless EnvOptions::model_dir says otherwise.
/// The build sets MAPG_MUJOCO_MODEL_DIR to the source tree's examples/mujoco/models.
inline std::filesystem::path default_model_dir() { return MAPG_MUJOCO_MODEL_DIR; }

namespace detail {

inline std::mutex& warning_mutex() {
  static std::mutex mutex;
  return mutex;
}
inline std::string& last_warning_text() {
  static std::string text;
  return text;
}
inline std::atomic<long>& warning_counter() {
  static std::atomic<long> count{0};
  return count;
}

// mju_user_error: must not return. The exception carries MuJoCo's message.
[[noreturn]] inline void throw_mujoco_error(const char* message) {
  throw Error("mujoco", std::string("MuJoCo error: ") + (message != nullptr ? message : "(no message)"));
}

// mju_user_warning: keep the text (the env quotes it when it reports a bad state) instead of printing.
inline void record_mujoco_warning(const char* message) {
  const std::lock_guard lock(warning_mutex());
  last_warning_text() = message != nullptr ? message : "";
  warning_counter().fetch_add(1);
}

}  // namespace detail

/// Installs mapg's MuJoCo error and warning handlers (process-global function pointers), once.
/// Called by Model::load; call it yourself before using any other MuJoCo function directly.
inline void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &detail::throw_mujoco_error;
    mju_user_warning = &detail::record_mujoco_warning;
  });
}

/// The text of the last MuJoCo warning seen in this process (empty if none) and how many there were.
inline std::string last_warning() {
  const std::lock_guard lock(detail::warning_mutex());
  return detail::last_warning_text();
}
inline long warning_count() { return detail::warning_counter().load(); }

/// The sizes a task expects of its model; Model::check_shape compares them with the compiled model.
struct ModelShape {
  int nq = 0;     ///< generalized coordinates (qpos)
  int nv = 0;     ///< degrees of freedom (qvel)
  int nu = 0;     ///< actuators (ctrl)
  int nbody = 0;  ///< bodies including the world body (0: not checked)
};

/// A compiled MuJoCo model (mjModel), immutable once loaded and shared by every env that uses it.
/// Create it with `Model::load(path)`; hold it as std::shared_ptr<const Model>.
class Model {
public:
  /// Parses and compiles an MJCF file. Throws mapg::Error with MuJoCo's message and the path.
  static std::shared_ptr<const Model> load(const std::filesystem::path& path) {
    install_handlers();
    if (!std::filesystem::exists(path)) {
      fail("mujoco.Model", "cannot load '", path.string(), "': the file does not exist");
    }
    std::array<char, 1000> error{};
    mjModel* raw = mj_loadXML(path.string().c_str(), nullptr, error.data(), static_cast<int>(error.size()));
    if (raw == nullptr) {
      fail("mujoco.Model", "cannot load '", path.string(), "': ", error[0] != '\0' ? error.data() : "unknown error");
    }
    return std::shared_ptr<const Model>(new Model(raw, path));
  }

  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  ~Model() = default;

  [[nodiscard]] const mjModel* get() const noexcept { return model_.get(); }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] int nq() const noexcept { return model_->nq; }
  [[nodiscard]] int nv() const noexcept { return model_->nv; }
  [[nodiscard]] int nu() const noexcept { return model_->nu; }
  [[nodiscard]] int nbody() const noexcept { return model_->nbody; }
  [[nodiscard]] double timestep() const noexcept { return model_->opt.timestep; }

  /// body_mass (nbody x 1), kg; row 0 is the world body.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> body_mass() const noexcept {
    return {model_->body_mass, model_->nbody};
  }
  [[nodiscard]] double total_mass() const noexcept { return body_mass().sum(); }
  /// qpos0 (nq x 1): the reference configuration mj_resetData restores.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qpos0() const noexcept { return {model_->qpos0, model_->nq}; }
  /// actuator_ctrlrange (nu x 2, row-major): [low, high] per actuator.
  [[nodiscard]] Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>> ctrl_range()
      const noexcept {
    return {model_->actuator_ctrlrange, model_->nu, 2};
  }
  /// Index of a named body, or -1.
  [[nodiscard]] int body_id(const std::string& name) const noexcept {
    return mj_name2id(model_.get(), mjOBJ_BODY, name.c_str());
  }

  /// Throws mapg::Error naming `task`, the size and both values unless the model has the expected sizes.
  void check_shape(const ModelShape& expected, std::string_view task) const {
    const auto check = [&](const char* what, int got, int want) {
      if (want != 0 && got != want) {
        fail(std::string(task), "model '", path_.string(), "' has ", what, " = ", got, ", the task expects ", want);
      }
    };
    check("nq", nq(), expected.nq);
    check("nv", nv(), expected.nv);
    check("nu", nu(), expected.nu);
    check("nbody", nbody(), expected.nbody);
    for (int i = 0; i < nu(); ++i) {
      if (model_->actuator_ctrllimited[i] == 0) {
        fail(std::string(task), "model '", path_.string(), "': actuator ", i,
             " has no ctrlrange (ctrllimited=\"true\" is required: the action bounds come from it)");
      }
    }
  }

private:
  struct Deleter {
    void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
  };
  Model(mjModel* raw, std::filesystem::path path) : model_(raw), path_(std::move(path)) {}

  std::unique_ptr<mjModel, Deleter> model_;
  std::filesystem::path path_;
};

/// Row-major read-only view of an (rows x cols) block of mjData, as MuJoCo lays it out.
template <int Cols>
using ConstRowsMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor>>;

/// One simulation state (mjData) of a shared Model; move-only, with an explicit deep copy `clone()`.
/// Each thread steps its own Data. The maps below view mjData's arrays in place (no copies).
class Data {
public:
  explicit Data(std::shared_ptr<const Model> model) : model_(std::move(model)) {
    require(model_ != nullptr, "mujoco.Data", "needs a model", "null");
    data_.reset(mj_makeData(model_->get()));
    if (!data_) fail("mujoco.Data", "mj_makeData failed for '", model_->path().string(), "'");
  }
  Data(Data&&) noexcept = default;
  Data& operator=(Data&&) noexcept = default;
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;
  ~Data() = default;

  /// A deep copy of this state (mj_copyData) on the same model.
  [[nodiscard]] Data clone() const {
    Data copy(model_);
    mj_copyData(copy.data_.get(), model_->get(), data_.get());
    copy.broken_ = broken_;
    return copy;
  }

  [[nodiscard]] const Model& model() const noexcept { return *model_; }
  [[nodiscard]] const std::shared_ptr<const Model>& shared_model() const noexcept { return model_; }
  [[nodiscard]] mjData* get() noexcept { return data_.get(); }
  [[nodiscard]] const mjData* get() const noexcept { return data_.get(); }

  [[nodiscard]] double time() const noexcept { return data_->time; }
  /// qpos (nq x 1), qvel (nv x 1), ctrl (nu x 1): writable state and input.
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qpos() noexcept { return {data_->qpos, model_->nq()}; }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qpos() const noexcept { return {data_->qpos, model_->nq()}; }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qvel() noexcept { return {data_->qvel, model_->nv()}; }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qvel() const noexcept { return {data_->qvel, model_->nv()}; }
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> ctrl() noexcept { return {data_->ctrl, model_->nu()}; }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> ctrl() const noexcept { return {data_->ctrl, model_->nu()}; }
  /// qfrc_actuator (nv x 1): actuator forces in joint space.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qfrc_actuator() const noexcept {
    return {data_->qfrc_actuator, model_->nv()};
  }
  /// xpos (nbody x 3): body frame positions; xipos (nbody x 3): body centres of mass (world frame).
  [[nodiscard]] ConstRowsMap<3> xpos() const noexcept { return {data_->xpos, model_->nbody(), 3}; }
  [[nodiscard]] ConstRowsMap<3> xipos() const noexcept { return {data_->xipos, model_->nbody(), 3}; }
  /// cinert (nbody x 10): COM-based inertia (6) and mass-related terms (4) per body.
  [[nodiscard]] ConstRowsMap<10> cinert() const noexcept { return {data_->cinert, model_->nbody(), 10}; }
  /// cvel (nbody x 6): COM-based velocity [3 rotational; 3 translational].
  [[nodiscard]] ConstRowsMap<6> cvel() const noexcept { return {data_->cvel, model_->nbody(), 6}; }
  /// cfrc_ext (nbody x 6): COM-based external (contact) force; filled only by mj_rnePostConstraint.
  [[nodiscard]] ConstRowsMap<6> cfrc_ext() const noexcept { return {data_->cfrc_ext, model_->nbody(), 6}; }

  /// x of the whole system's centre of mass: Σ body_mass·xipos / Σ body_mass (world frame).
  [[nodiscard]] Eigen::Vector3d mass_center() const noexcept {
    const auto mass = model_->body_mass();
    return (xipos().transpose() * mass) / mass.sum();
  }

  /// mj_resetData: qpos = qpos0, everything else zero. Clears the broken mark. Derived fields are stale
  /// until forward().
  void reset() {
    mj_resetData(model_->get(), data_.get());
    broken_ = false;
  }
  /// mj_forward: recompute every derived quantity of the current qpos/qvel (after writing them).
  void forward() {
    guarded([&] { mj_forward(model_->get(), data_.get()); });
  }
  /// mj_rnePostConstraint: fill cacc, cfrc_int and cfrc_ext (mj_step does not, without force sensors).
  void rne_post_constraint() {
    guarded([&] { mj_rnePostConstraint(model_->get(), data_.get()); });
  }

  /// `count` calls of mj_step with the current ctrl. MuJoCo resets the state silently when qpos, qvel or
  /// qacc become NaN/Inf or exceed 1e10 (mj_checkPos/Vel/Acc); this detects it through the warning
  /// counters (and time going backwards) and throws mapg::Error naming `who`, the env step `env_step`, the
  /// quantity and the index. The Data is then broken until reset(): never train on a state MuJoCo
  /// replaced behind our back. Nothing is allocated unless it fails.
  void step(int count, std::string_view who, int env_step = 0) {
    if (broken_) {
      fail(std::string(who), "step ", env_step,
           ": the simulation state is broken by an earlier error; call reset() first");
    }
    static constexpr std::array<std::pair<int, const char*>, 4> checked{
        {{mjWARN_BADQPOS, "qpos"}, {mjWARN_BADQVEL, "qvel"}, {mjWARN_BADQACC, "qacc"}, {mjWARN_BADCTRL, "ctrl"}}};
    for (const auto& [warning, name] : checked) data_->warning[warning].number = 0;
    for (int i = 0; i < count; ++i) {
      const double time_before = data_->time;
      guarded([&] { mj_step(model_->get(), data_.get()); });
      for (const auto& [warning, name] : checked) {
        if (data_->warning[warning].number > 0) {
          broken_ = true;
          fail(std::string(who), "step ", env_step, ": MuJoCo found a bad number (NaN, Inf or |x| > 1e10) in ", name,
               " at index",
               " ", data_->warning[warning].lastinfo, " during physics substep ", i + 1, " of ", count,
               " and reset the state internally; the episode cannot continue (last MuJoCo warning: '",
               last_warning(), "')");
        }
      }
      if (!(data_->time > time_before)) {
        broken_ = true;
        fail(std::string(who), "step ", env_step, ": the simulation time went from ", time_before, " to ", data_->time,
             " in one physics step: MuJoCo reset the state internally");
      }
    }
  }

  /// True after an error inside MuJoCo or a detected internal reset, until reset().
  [[nodiscard]] bool broken() const noexcept { return broken_; }

private:
  struct Deleter {
    void operator()(mjData* d) const noexcept { mj_deleteData(d); }
  };

  // An exception from MuJoCo's error handler leaves mjData's stack and derived fields undefined.
  template <class F>
  void guarded(F&& f) {
    try {
      f();
    } catch (...) {
      broken_ = true;
      throw;
    }
  }

  std::shared_ptr<const Model> model_;
  std::unique_ptr<mjData, Deleter> data_;
  bool broken_ = false;
};

/// The reward of one step split into its terms, as Gymnasium v4 reports them in `info`.
/// reward = forward + healthy − ctrl_cost − contact_cost.
struct RewardTerms {
  double forward = 0.0;       ///< forward_reward_weight · Δx / dt
  double ctrl_cost = 0.0;     ///< ctrl_cost_weight · Σ a²
  double healthy = 0.0;       ///< the alive bonus (Hopper, Walker2d, Humanoid)
  double contact_cost = 0.0;  ///< 0 in v4 (Humanoid's v1/v5 term; kept so the sum is explicit)
  double x_velocity = 0.0;    ///< Δx / dt of the tracked position (torso x, or COM x for Humanoid)

  [[nodiscard]] double total() const noexcept { return forward + healthy - ctrl_cost - contact_cost; }
};

/// Settings shared by every task env.
struct EnvOptions {
  int max_episode_steps = 1000;                           ///< time limit, a truncation (>= 1)
  std::filesystem::path model_dir = default_model_dir();  ///< where `Task::model_file` is looked up
};

/// The time limit as a setting: TaskEnv checks EnvOptions::max_episode_steps with it, and MujocoSettings
/// (mujoco_settings.hpp) describes its own with it.
template <class Steps>
Setting<Steps> time_limit_setting(Steps& steps) {
  return Setting("max_episode_steps", steps, "time limit in env steps; reaching it truncates the episode").at_least(1);
}

/// What a task header provides (hopper.hpp is the example to read):
///   static constexpr std::string_view name, model_file; static constexpr ModelShape shape;
///   static constexpr Index observation_size; static constexpr int frame_skip;
///   static constexpr bool needs_contact_forces (call mj_rnePostConstraint after the substeps);
///   void validate() const;                 throws mapg::Error for a bad config (`config.validate()`)
///   void reset_noise(Data&, Rng&) const;   perturbs qpos/qvel after mj_resetData (mj_forward follows)
///   double position(const Data&) const;    the x whose rate of change is rewarded
///   void observe(const Data&, Eigen::Ref<Eigen::VectorXd>) const;
///   RewardTerms reward(const Data&, double x_before, double x_after, double dt, const Eigen::VectorXd& a) const;
///   bool terminated(const Data&) const;
template <class T>
concept Task = requires(const T& task, Data& data, const Data& cdata, Rng& rng, Eigen::Ref<Eigen::VectorXd> out,
                        const Eigen::VectorXd& action) {
  { T::name } -> std::convertible_to<std::string_view>;
  { T::model_file } -> std::convertible_to<std::string_view>;
  { T::shape } -> std::convertible_to<ModelShape>;
  { T::observation_size } -> std::convertible_to<Index>;
  { T::frame_skip } -> std::convertible_to<int>;
  { T::needs_contact_forces } -> std::convertible_to<bool>;
  task.validate();
  task.reset_noise(data, rng);
  { task.position(cdata) } -> std::convertible_to<double>;
  task.observe(cdata, out);
  { task.reward(cdata, 0.0, 0.0, 0.0, action) } -> std::same_as<RewardTerms>;
  { task.terminated(cdata) } -> std::convertible_to<bool>;
};

/// A MuJoCo task's physics as a raw env, with no checks and no time limit: the inside of `TaskEnv<T, S>`, which
/// adds both (CheckedEnv, TimeLimit). Use TaskEnv; the core is for code that guarantees what CheckedEnv checks.
///
/// step: ctrl = action (not clipped: MuJoCo clamps its own copy to ctrlrange, and the control cost uses the
/// action as given, as Gymnasium does), frame_skip × mj_step, mj_rnePostConstraint if the task observes
/// contact forces, then reward, termination and observation. Physics is double whatever `S` is.
/// Move-only; `clone()` copies the whole state.
template <Task T, Scalar S = float>
class TaskCore {
public:
  using Scalar = S;
  using TaskType = T;

  /// Uses an already loaded (shared) model; its sizes are checked against the task's, and the task and the
  /// options are validated.
  TaskCore(std::shared_ptr<const Model> model, T task, EnvOptions options)
      : task_(std::move(task)), options_(std::move(options)), data_(check(std::move(model))) {
    task_.validate();
    time_limit_setting(options_.max_episode_steps).check(std::string(T::name) + ".max_episode_steps");
    const auto range = data_.model().ctrl_range();
    action_low_ = range.col(0).cast<S>();
    action_high_ = range.col(1).cast<S>();
    action_ = Eigen::VectorXd::Zero(data_.model().nu());
    observation_ = Eigen::VectorXd::Zero(T::observation_size);
  }

  TaskCore(TaskCore&&) noexcept = default;
  TaskCore& operator=(TaskCore&&) noexcept = default;
  TaskCore(const TaskCore&) = delete;
  TaskCore& operator=(const TaskCore&) = delete;

  /// A deep copy: same model, task, options and state.
  [[nodiscard]] TaskCore clone() const { return TaskCore(*this, data_.clone()); }

  [[nodiscard]] std::string_view name() const noexcept { return T::name; }
  [[nodiscard]] Index observation_size() const noexcept { return T::observation_size; }
  [[nodiscard]] Index action_size() const noexcept { return data_.model().nu(); }
  [[nodiscard]] const Vector<S>& action_low() const noexcept { return action_low_; }
  [[nodiscard]] const Vector<S>& action_high() const noexcept { return action_high_; }

  /// mj_resetData, the task's reset noise (drawn from `rng`), mj_forward. Returns the first observation.
  Vector<S> reset(Rng& rng) {
    data_.reset();
    task_.reset_noise(data_, rng);
    data_.forward();
    steps_ = 0;
    last_reward_ = {};
    return observe();
  }

  /// One env step of frame_skip physics steps. A MuJoCo error or internal reset throws (Data::step).
  Step<S> step(const Eigen::Ref<const Vector<S>>& action) {
    action_ = action.template cast<double>();
    data_.ctrl() = action_;
    const double x_before = task_.position(data_);
    data_.step(T::frame_skip, T::name, steps_ + 1);
    if constexpr (T::needs_contact_forces) data_.rne_post_constraint();
    const double x_after = task_.position(data_);
    last_reward_ = task_.reward(data_, x_before, x_after, dt(), action_);
    ++steps_;

    Step<S> result;
    result.reward = static_cast<S>(last_reward_.total());
    result.terminated = task_.terminated(data_);
    result.observation = observe();
    return result;
  }

  /// Overwrites qpos (nq) and qvel (nv) and recomputes derived quantities (mj_forward).
  void set_state(const Eigen::Ref<const Eigen::VectorXd>& qpos, const Eigen::Ref<const Eigen::VectorXd>& qvel) {
    const std::string who = std::string(T::name) + ".set_state";
    require(qpos.size() == data_.model().nq(), who, "qpos must have size nq = " + std::to_string(data_.model().nq()),
            qpos.size());
    require(qvel.size() == data_.model().nv(), who, "qvel must have size nv = " + std::to_string(data_.model().nv()),
            qvel.size());
    require(qpos.allFinite() && qvel.allFinite(), who, "qpos and qvel must be finite", "a NaN or Inf");
    data_.qpos() = qpos;
    data_.qvel() = qvel;
    data_.forward();
  }

  /// The current observation (recomputed from the state).
  [[nodiscard]] Vector<S> observation() const {
    Eigen::VectorXd out(T::observation_size);
    task_.observe(data_, out);
    return out.cast<S>();
  }

  [[nodiscard]] const RewardTerms& last_reward() const noexcept { return last_reward_; }
  [[nodiscard]] const Eigen::VectorXd& last_action() const noexcept { return action_; }
  [[nodiscard]] double dt() const noexcept { return data_.model().timestep() * T::frame_skip; }
  [[nodiscard]] const T& task() const noexcept { return task_; }
  [[nodiscard]] const EnvOptions& options() const noexcept { return options_; }
  [[nodiscard]] const Data& data() const noexcept { return data_; }

private:
  TaskCore(const TaskCore& other, Data data)
      : task_(other.task_), options_(other.options_), data_(std::move(data)), action_low_(other.action_low_),
        action_high_(other.action_high_), action_(other.action_), observation_(other.observation_),
        last_reward_(other.last_reward_), steps_(other.steps_) {}

  static Data check(std::shared_ptr<const Model> model) {
    require(model != nullptr, std::string(T::name), "needs a model", "null");
    model->check_shape(T::shape, T::name);
    return Data(std::move(model));
  }

  // The observation of the current state, through the preallocated double buffer.
  Vector<S> observe() {
    task_.observe(data_, observation_);
    return observation_.cast<S>();
  }

  T task_;
  EnvOptions options_;
  Data data_;
  Vector<S> action_low_;
  Vector<S> action_high_;
  Eigen::VectorXd action_;
  Eigen::VectorXd observation_;
  RewardTerms last_reward_{};
  int steps_ = 0;  // for Data::step's messages
};

/// A MuJoCo task as a mapg::Env: Gymnasium v4 step semantics over a Task description.
/// `TaskEnv<Hopper> env;` loads the model from EnvOptions::model_dir; several envs on several threads share
/// one model through `TaskEnv<Hopper> env(model);`. Then `reset(rng)` and `step(action)` as for any Env.
///
/// The physics are TaskCore's; the episode is truncated at `options.max_episode_steps` (TimeLimit), and
/// CheckedEnv refuses, naming the task and the step, a step before reset or after the end, a wrong action size,
/// a non-finite action, observation or reward, and any step after an error inside MuJoCo until reset().
/// Move-only; `clone()` copies the whole state and episode status.
template <Task T, Scalar S = float>
class TaskEnv : public CheckedEnv<TimeLimit<TaskCore<T, S>>> {
  using Base = CheckedEnv<TimeLimit<TaskCore<T, S>>>;

public:
  using Core = TaskCore<T, S>;
  using TaskType = T;

  /// Loads options.model_dir / T::model_file.
  explicit TaskEnv(T task = {}, EnvOptions options = {})
      : TaskEnv(Model::load(options.model_dir / std::string(T::model_file)), std::move(task), options) {}

  /// Uses an already loaded (shared) model; its sizes are checked against the task's.
  explicit TaskEnv(std::shared_ptr<const Model> model, T task = {}, EnvOptions options = {})
      : Base(limited(Core(std::move(model), std::move(task), std::move(options)))) {}

  /// A deep copy: same model, task, options, state and episode status.
  [[nodiscard]] TaskEnv clone() const { return TaskEnv(Base::clone()); }

  /// Overwrites qpos (nq) and qvel (nv) and recomputes derived quantities (mj_forward); keeps the step
  /// count and episode status. For tests and analyses that need a given state (call after reset()).
  void set_state(const Eigen::Ref<const Eigen::VectorXd>& qpos, const Eigen::Ref<const Eigen::VectorXd>& qvel) {
    core().set_state(qpos, qvel);
  }
  /// The current observation (recomputed from the state).
  [[nodiscard]] Vector<S> observation() const { return core().observation(); }
  /// The terms of the last step's reward.
  [[nodiscard]] const RewardTerms& last_reward() const noexcept { return core().last_reward(); }
  /// The last action as written to ctrl (double, unclipped).
  [[nodiscard]] const Eigen::VectorXd& last_action() const noexcept { return core().last_action(); }
  /// Seconds of simulated time per env step: timestep · frame_skip.
  [[nodiscard]] double dt() const noexcept { return core().dt(); }
  [[nodiscard]] const T& task() const noexcept { return core().task(); }
  [[nodiscard]] const EnvOptions& options() const noexcept { return core().options(); }
  [[nodiscard]] const Data& data() const noexcept { return core().data(); }
  [[nodiscard]] const Model& model() const noexcept { return core().data().model(); }
  [[nodiscard]] const std::shared_ptr<const Model>& shared_model() const noexcept {
    return core().data().shared_model();
  }

private:
  explicit TaskEnv(Base base) : Base(std::move(base)) {}

  static TimeLimit<Core> limited(Core core) {
    const int limit = core.options().max_episode_steps;
    return TimeLimit<Core>(std::move(core), limit);
  }

  [[nodiscard]] Core& core() noexcept { return this->inner().inner(); }
  [[nodiscard]] const Core& core() const noexcept { return this->inner().inner(); }
};

namespace detail {

/// Adds U(−scale, scale) to every entry of `v`, in order (numpy's uniform(low, high, size) draw order).
inline void add_uniform_noise(Eigen::Ref<Eigen::VectorXd> v, Rng& rng, double scale) {
  for (Index i = 0; i < v.size(); ++i) v[i] += uniform(rng, -scale, scale);
}

/// v4's reset noise of most tasks: U(−scale, scale) on every qpos, then on every qvel entry.
inline void add_uniform_reset_noise(Data& data, Rng& rng, double scale) {
  add_uniform_noise(data.qpos(), rng, scale);
  add_uniform_noise(data.qvel(), rng, scale);
}

/// The terms every task shares: x velocity Δx/dt, forward reward weight·velocity, control cost weight·Σa².
/// (`config` is any task config with forward_reward_weight and ctrl_cost_weight.)
template <class Config>
RewardTerms forward_and_control(const Config& config, double x_before, double x_after, double dt,
                                const Eigen::VectorXd& action) {
  RewardTerms terms;
  terms.x_velocity = (x_after - x_before) / dt;
  terms.forward = config.forward_reward_weight * terms.x_velocity;
  terms.ctrl_cost = config.ctrl_cost_weight * action.squaredNorm();
  return terms;
}

/// Gymnasium v4's alive bonus: paid while healthy, and on every step (the terminal one included) when
/// unhealthy states end the episode.
template <class Config>
double healthy_bonus(const Config& config, bool healthy) {
  return (config.terminate_when_unhealthy || healthy) ? config.healthy_reward : 0.0;
}

}  // namespace detail

}  // namespace mapg::mujoco
