#pragma once
// The run records of a training run: episodes.csv (one row per finished episode, appended and flushed
// as the run goes) and eval.csv (one row per evaluation episode, written at once).

#include "mapg/train/csv.hpp"
#include "mapg/train/evaluate.hpp"
#include "mapg/train/loop.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace mapg {

/// The columns of episodes.csv, in the order `EpisodeLog` writes them (the fields of EpisodeRecord).
inline std::vector<std::string> episode_csv_header() {
  return {"episode", "end_step", "length",  "return",           "terminated", "truncated",
          "seconds", "elapsed_seconds", "updates", "mean_critic_loss", "mean_q"};
}

/// episodes.csv, written while training: create it (header row), then `write(record)` per episode,
/// typically from `TrainHooks::on_episode`. Each row is flushed, so a crash keeps all finished episodes.
/// Means over no updates are written as `nan`.
class EpisodeLog {
public:
  /// Starts `path` anew, or with `append` continues it (a resumed run).
  explicit EpisodeLog(const std::filesystem::path& path, bool append = false)
      : csv_(path, episode_csv_header(), append) {}

  void write(const EpisodeRecord& r) {
    csv_.write_row(r.episode, r.end_step, r.length, r.episode_return, r.terminated, r.truncated, r.seconds,
                   r.elapsed_seconds, r.updates, r.mean_critic_loss, r.mean_q);
  }

  /// Closes the file, reporting a failure the destructor would hide.
  void close() { csv_.close(); }

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return csv_.path(); }

private:
  CsvWriter csv_;
};

/// The columns of eval.csv.
inline std::vector<std::string> evaluation_csv_header() { return {"episode", "return", "length"}; }

/// The rows of eval.csv: one per evaluation episode (0-based index, return, length).
inline CsvTable evaluation_table(const Evaluation& evaluation) {
  CsvTable table(evaluation_csv_header());
  for (std::size_t e = 0; e < evaluation.returns.size(); ++e) {
    table.add_row(e, evaluation.returns[e], evaluation.lengths[e]);
  }
  return table;
}

/// Writes eval.csv for `evaluation` at `path`, atomically; mapg::Error with the path on failure.
inline void save_evaluation_csv(const std::filesystem::path& path, const Evaluation& evaluation) {
  evaluation_table(evaluation).save(path);
}

}  // namespace mapg
