#!/usr/bin/python3
"""Draws the learning curve of one training run of mapg's `train` program.

Reads DIR/episodes.csv (one row per training episode) and, if present, DIR/eval.csv (one row per
evaluation episode), DIR/eval_curve.csv and DIR/config.json (for the title), and writes DIR/learning_curve.png: the return
of every episode against the environment step at its end, a moving average, the evaluations while
training if DIR/eval_curve.csv is there (train's evaluation.every), and the final evaluation as a
horizontal band (mean +- 3 sigma, the thesis's measure, Tables 5.2-5.3).

It uses Debian's /usr/bin/python3 because that is where python3-matplotlib is installed.
"""

import argparse
import csv
import json
import math
import os
import sys

from mapg_figures import save_figure


def fail(message):
    print(f"plot_learning_curve: {message}", file=sys.stderr)
    sys.exit(1)


def read_rows(path, required):
    """The rows of a CSV file as dicts, after checking that the columns in `required` exist."""
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            missing = [name for name in required if name not in (reader.fieldnames or [])]
            if missing:
                fail(f"{path} has no column(s) {', '.join(missing)} (columns: {reader.fieldnames})")
            return list(reader)
    except FileNotFoundError:
        fail(f"{path} does not exist; run the train program with --out pointing at this directory first")
    except OSError as error:
        fail(f"cannot read {path}: {error}")


def number(row, name, path, line):
    try:
        return float(row[name])
    except (TypeError, ValueError):
        fail(f"{path}, row {line}: column {name} is not a number ({row[name]!r})")


def moving_average(values, window):
    """Mean of the last `window` values at every position (fewer at the start)."""
    result = []
    total = 0.0
    for i, value in enumerate(values):
        total += value
        if i >= window:
            total -= values[i - window]
        result.append(total / min(i + 1, window))
    return result


def title_from(directory):
    path = os.path.join(directory, "config.json")
    try:
        with open(path, encoding="utf-8") as handle:
            config = json.load(handle)
    except FileNotFoundError:
        return os.path.basename(os.path.normpath(directory))
    except (OSError, json.JSONDecodeError) as error:
        fail(f"cannot read {path}: {error}")
    env = config.get("env", {})
    agent = config.get("agent", {})
    env_name = env.get("name", "?") if isinstance(env, dict) else env
    algo = agent.get("name", "?") if isinstance(agent, dict) else config.get("algo", "?")
    heads = agent.get("heads", "?") if isinstance(agent, dict) else config.get("heads", "?")
    parts = [str(env_name), str(algo).upper(), f"M = {heads}", f"seed {config.get('seed', '?')}"]
    if config.get("preset"):
        parts.append(f"preset {config['preset']}")
    return ", ".join(parts)


def main():
    parser = argparse.ArgumentParser(
        description="Plot episode return against environment step for one run of mapg's train program: "
                    "reads DIR/episodes.csv (and DIR/eval.csv, DIR/config.json if present), "
                    "writes DIR/learning_curve.png.")
    parser.add_argument("directory", metavar="DIR", help="the run directory (the train program's --out)")
    parser.add_argument("--window", type=int, default=10,
                        help="episodes in the moving average (default 10)")
    parser.add_argument("--output", metavar="PNG", help="where to write the figure (default DIR/learning_curve.png)")
    args = parser.parse_args()
    if args.window < 1:
        fail(f"--window must be >= 1 (got {args.window})")
    if not os.path.isdir(args.directory):
        fail(f"{args.directory} is not a directory")

    episodes_path = os.path.join(args.directory, "episodes.csv")
    rows = read_rows(episodes_path, ["end_step", "return"])
    if not rows:
        fail(f"{episodes_path} has no episodes yet (the run finished none)")
    steps = [number(row, "end_step", episodes_path, i + 2) for i, row in enumerate(rows)]
    returns = [number(row, "return", episodes_path, i + 2) for i, row in enumerate(rows)]

    evaluation = None
    eval_path = os.path.join(args.directory, "eval.csv")
    if os.path.exists(eval_path):
        eval_rows = read_rows(eval_path, ["return"])
        values = [number(row, "return", eval_path, i + 2) for i, row in enumerate(eval_rows)]
        if values:
            mean = sum(values) / len(values)
            sigma = math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))  # population sigma
            evaluation = (mean, sigma, len(values))

    # With evaluation.every, train's noise-free evaluations while training: step, episodes, mean, ...
    curve = []
    curve_path = os.path.join(args.directory, "eval_curve.csv")
    if os.path.exists(curve_path):
        curve_rows = read_rows(curve_path, ["step", "episodes", "mean"])
        curve = [(number(row, "step", curve_path, i + 2), number(row, "mean", curve_path, i + 2),
                  int(number(row, "episodes", curve_path, i + 2))) for i, row in enumerate(curve_rows)]

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as error:
        fail(f"matplotlib is not available to {sys.executable} ({error}); "
             "on Debian: apt-get install python3-matplotlib")

    figure, axes = plt.subplots(figsize=(8, 4.5), dpi=120)
    axes.plot(steps, returns, color="tab:blue", alpha=0.3, linewidth=0.8, marker=".", markersize=3,
              label="episode return")
    axes.plot(steps, moving_average(returns, args.window), color="tab:blue", linewidth=2,
              label=f"moving average ({args.window} episodes)")
    if curve:
        best = max(curve, key=lambda point: point[1])
        axes.plot([p[0] for p in curve], [p[1] for p in curve], color="tab:green", linewidth=1.5, marker="o",
                  markersize=3, label=f"evaluations while training ({curve[0][2]} episodes each; "
                                      f"best {best[1]:.1f} at step {best[0]:.0f})")
    if evaluation is not None:
        mean, sigma, count = evaluation
        axes.axhspan(mean - 3 * sigma, mean + 3 * sigma, color="tab:orange", alpha=0.15)
        axes.axhline(mean, color="tab:orange", linewidth=1.5,
                     label=f"evaluation: {mean:.1f} \u00b1 {3 * sigma:.1f} (mean \u00b1 3\u03c3, {count} episodes)")
    axes.set_xlabel("environment step")
    axes.set_ylabel("episode return")
    axes.set_title(title_from(args.directory))
    axes.grid(True, alpha=0.3)
    axes.legend(loc="lower right", fontsize="small")
    figure.tight_layout()

    output = args.output or os.path.join(args.directory, "learning_curve.png")
    try:
        save_figure(figure, output)
    except OSError as error:
        fail(f"cannot write {output}: {error}")
    print(f"wrote {output}")


if __name__ == "__main__":
    main()
