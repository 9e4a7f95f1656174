#pragma once
// What the refusal tests compare: an agent's whole learning state and its caller's engine, taken as the
// checkpoint the agent would save now (every network and target, the Adam moments and step counts, the update
// count, the observation statistics, the noise state, the last head, the replay of an agent that has one, the
// workers' streams of A3C, and the engine), and `check_refused`, which asserts that a refused call changed none
// of it. Catch2 assertions.

#include "checkpoint_damage.hpp"

#include <mapg/core/error.hpp>
#include <mapg/core/random.hpp>
#include <mapg/train/checkpoint.hpp>

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <unistd.h>

/// The learning state of `agent` and `rng` now, as the fields of a checkpoint.
template <class Agent>
CheckpointFile learning_state(Agent& agent, const mapg::Rng& rng) {
  static int taken = 0;
  const auto path = std::filesystem::temp_directory_path() /
                    ("mapg_learning_state_" + std::to_string(::getpid()) + "_" + std::to_string(taken++) + ".ckpt");
  constexpr bool has_replay = requires { agent.replay(); };
  mapg::save_checkpoint(path, agent, rng, "snapshot", {.include_replay = has_replay});
  CheckpointFile state(read_bytes(path));
  std::filesystem::remove(path);
  return state;
}

/// The names of the fields whose shape or values differ between `before` and `agent` and `rng` now, in file
/// order and separated by spaces; empty when nothing changed (so that a failed check lists them).
template <class Agent>
std::string changes_since(const CheckpointFile& before, Agent& agent, const mapg::Rng& rng) {
  const CheckpointFile now = learning_state(agent, rng);
  std::string changed;
  for (const auto& field : now.fields) {
    bool same = false;
    for (const auto& old : before.fields) {
      if (old.name == field.name) {
        same = old.kind == field.kind && old.rows == field.rows && old.cols == field.cols && old.values == field.values;
      }
    }
    if (!same) changed += (changed.empty() ? "" : " ") + field.name;
  }
  return changed;
}

/// Checks that `refused()` throws a mapg::Error whose message matches `message`, and that the whole learning
/// state of `agent` and the engine `rng` are then as they were before the call.
template <class Agent, class Call, class Matcher>
void check_refused(Agent& agent, const mapg::Rng& rng, Call refused, const Matcher& message) {
  const CheckpointFile before = learning_state(agent, rng);
  try {
    refused();
    FAIL_CHECK("the call was not refused");
  } catch (const mapg::Error& e) {
    CHECK_THAT(std::string(e.what()), message);
  }
  CHECK(changes_since(before, agent, rng) == "");
}
