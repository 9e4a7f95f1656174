#pragma once
// The run records of a training run: episodes.csv (one row per finished episode, appended and flushed
// as the run goes) and eval.csv (one row per evaluation episode, written at once).

#include "mapg/train/csv.hpp"
#include "mapg/train/evaluate.hpp"
#include "mapg/train/loop.hpp"

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace mapg {

/// Whether episodes.csv holds the two wall-clock columns (`seconds`, `elapsed_seconds`). They differ from one run
/// of the same settings to the next, so a record meant to be reproduced byte for byte leaves them out.
enum class WallClock { included, excluded };

/// The columns of episodes.csv, in the order `EpisodeLog` writes them (the fields of EpisodeRecord).
inline std::vector<std::string> episode_csv_header(WallClock wall_clock = WallClock::included) {
  std::vector<std::string> header{"episode", "end_step", "length", "return", "terminated", "truncated"};
  if (wall_clock == WallClock::included) header.insert(header.end(), {"seconds", "elapsed_seconds"});
  header.insert(header.end(),
                {"updates", "mean_critic_loss", "mean_q", "mean_head_std", "mean_q_deviation", "actor_saturation"});
  return header;
}

/// episodes.csv, written while training: create it (header row), then `write(record)` per episode,
/// typically from `TrainHooks::on_episode`. Each row is flushed, so a crash keeps all finished episodes.
/// Means over no updates are written as `nan`.
class EpisodeLog {
public:
  /// Starts `path` anew, or with `append` continues it (a resumed run).
  explicit EpisodeLog(const std::filesystem::path& path, bool append = false,
                      WallClock wall_clock = WallClock::included)
      : csv_(path, episode_csv_header(wall_clock), append), wall_clock_(wall_clock) {}

  void write(const EpisodeRecord& r) {
    if (wall_clock_ == WallClock::included) {
      csv_.write_row(r.episode, r.end_step, r.length, r.episode_return, r.terminated, r.truncated, r.seconds,
                     r.elapsed_seconds, r.updates, r.mean_critic_loss, r.mean_q, r.mean_head_std, r.mean_q_deviation,
                     r.actor_saturation);
    } else {
      csv_.write_row(r.episode, r.end_step, r.length, r.episode_return, r.terminated, r.truncated, r.updates,
                     r.mean_critic_loss, r.mean_q, r.mean_head_std, r.mean_q_deviation, r.actor_saturation);
    }
  }

  /// Closes the file, reporting a failure the destructor would hide.
  void close() { csv_.close(); }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return csv_.path(); }

private:
  CsvWriter csv_;
  WallClock wall_clock_;
};

/// A per-episode column of eval.csv beyond the protocol's own (a task's metric, e.g. TORCS's distance raced).
struct EvaluationColumn {
  std::string name;
  std::vector<double> values;  ///< one per evaluation episode
};

/// The columns of eval.csv, then the names of `extra`.
inline std::vector<std::string> evaluation_csv_header(const std::vector<EvaluationColumn>& extra = {}) {
  std::vector<std::string> header{"episode", "return", "length", "head_std", "q_deviation"};
  for (const auto& column : extra) header.push_back(column.name);
  return header;
}

/// The rows of eval.csv: one per evaluation episode (0-based index, return, length, the episode's mean head σ and
/// Eq. 5.1 deviation — `nan` unless measured — and the `extra` columns).
inline CsvTable evaluation_table(const Evaluation& evaluation, const std::vector<EvaluationColumn>& extra = {}) {
  const std::size_t episodes = evaluation.returns.size();
  const auto measured = [&](const std::vector<double>& values, const char* name) {
    if (!values.empty() && values.size() != episodes) {
      fail("evaluation_table", name, " has ", values.size(), " values for ", episodes, " episodes");
    }
    return !values.empty();
  };
  const bool has_std = measured(evaluation.head_std, "head_std");
  const bool has_deviation = measured(evaluation.q_deviation, "q_deviation");
  for (const auto& column : extra) {
    if (column.values.size() != episodes) {
      fail("evaluation_table", "column '", column.name, "' has ", column.values.size(), " values for ", episodes,
           " episodes");
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CsvTable table(evaluation_csv_header(extra));
  std::vector<double> row;
  for (std::size_t e = 0; e < episodes; ++e) {
    row.assign({static_cast<double>(e), evaluation.returns[e], static_cast<double>(evaluation.lengths[e]),
                has_std ? evaluation.head_std[e] : nan, has_deviation ? evaluation.q_deviation[e] : nan});
    for (const auto& column : extra) row.push_back(column.values[e]);
    table.add_numeric_row(row);
  }
  return table;
}

/// Writes eval.csv for `evaluation` (and `extra` columns) at `path`, atomically; mapg::Error with the path on failure.
inline void save_evaluation_csv(const std::filesystem::path& path, const Evaluation& evaluation,
                                const std::vector<EvaluationColumn>& extra = {}) {
  evaluation_table(evaluation, extra).save(path);
}

}  // namespace mapg
