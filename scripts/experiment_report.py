#!/usr/bin/python3
"""Turns an experiment directory (written by mapg-experiment) into the thesis's tables and figures.

Reads DIR/experiment.json and, for every run it lists, DIR/<run dir>/summary.json, eval*.csv,
episodes.csv and trace.csv (the files the experiment runner and the train program write), and writes
DIR/report.md (Markdown) and DIR/figures/*.png, one section per entry of the experiment's "reports"
list. The tables are also printed to stdout, followed by the path of report.md.

Report kinds: score_table (Tables 5.2/5.3), box_plot (Fig. 5.2), learning_curves (Figs. 5.5/5.6),
evaluation_curves (the evaluations during training of eval_curve.csv: each run's best, the TD3 paper's measure,
beside its final evaluation, and their curves), sampler_table (Sec. 5.5, Eq. 5.1), trace (Fig. 5.3),
spread_curve (Fig. 5.4), wall_clock, saturation_table (the share of the actor's outputs with |tanh| > 0.99 at
given training steps, beside each run's final score), episode_ends.

Numbers: a cell is the mean and the population standard deviation (divide by n) of the per-episode
values pooled over all seeds, printed as "mean ± 3σ" (the thesis's measure). Both numbers are
rounded to integers when |mean| >= 100 and to one decimal otherwise. `nan` values (not measured)
are left out; a cell without any value prints "—". The Eq. 5.1 deviation is printed in percent with
two decimals, head standard deviations with three significant digits. Runs without summary.json are
listed as missing and their cells say "(n of N seeds)"; a malformed file is an error (exit status 1).
Figures are named figures/<experiment name>-<box|curves|evaluations|trace|spread>.png (a repeated kind adds
-2, -3).

Statistics over runs (rl_stats.py, after Agarwal et al. 2021): a score_table also gives, per env and
agent, the mean and the interquartile mean (IQM) of the runs' scores (a run's score: the mean of its
evaluation episodes), each with a 95 % percentile bootstrap interval, printed "estimate [low, high]"
("estimate (1 run)" when there is no interval), and the probability of improvement P(X > Y) of the
MAPG agents (or the report's "compare" agents) over DDPG (or the report's "baseline"), per env and
averaged over the envs, with a stratified bootstrap interval; "comparisons": [{"baseline": ..., "compare":
[...]}, ...] gives one such table per baseline instead. With "normalization": {env: [low, high]}
it adds the mean and IQM of the normalised scores over all envs. Learning curves have bootstrap
bands (of the mean, or with "statistic": "iqm" the IQM, over seeds). The intervals use a fixed seed
(--bootstrap-seed) and --resamples resamples, so a report is reproducible.

Tables need only the standard library, the statistics over runs numpy (Debian's python3-numpy; without
it they are left out with a note); figures need matplotlib (Debian's python3-matplotlib, hence
/usr/bin/python3), imported only when figures are drawn.
"""

import argparse
import csv
import json
import math
import os
import re
import sys

from mapg_figures import save_figure

PROGRAM = "experiment_report"
DASH = "\u2014"
PM = "\u00b1"
KINDS = ("score_table", "box_plot", "learning_curves", "evaluation_curves", "sampler_table", "trace", "spread_curve",
         "wall_clock", "saturation_table", "episode_ends")
EVAL_COLUMNS = ("episode", "return", "length", "head_std", "q_deviation", "distance", "laps", "braking_share")
END_REASONS = ("off_track", "backwards", "stuck", "time_limit")
CURVE_BINS = 50


class ReportError(Exception):
    """A problem with the input that ends the program with a one-line message."""


BOOLEANS = {"true": 1.0, "false": 0.0}  # episodes.csv's terminated and truncated columns


def fail(message):
    raise ReportError(message)


def warn(message):
    print(f"{PROGRAM}: warning: {message}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------------------
# Numbers and their formatting

def mean_sigma(values):
    """Mean and population standard deviation (divide by n) of a non-empty list."""
    n = len(values)
    mean = math.fsum(values) / n
    return mean, math.sqrt(math.fsum((v - mean) ** 2 for v in values) / n)


def _fixed(value, decimals):
    text = f"{value:.{decimals}f}"
    return text[1:] if re.fullmatch(r"-0(\.0*)?", text) else text


def decimals_for(mean):
    """Integers for scores of magnitude >= 100, one decimal below (the thesis prints integers)."""
    return 0 if abs(mean) >= 100 else 1


def format_value(value):
    return DASH if value is None else _fixed(value, decimals_for(value))


def format_pm(values):
    """"mean ± 3σ" of per-episode values, or "—" when there are none."""
    if not values:
        return DASH
    mean, sigma = mean_sigma(values)
    digits = decimals_for(mean)
    return f"{_fixed(mean, digits)} {PM} {_fixed(3 * sigma, digits)}"


def format_given(value):
    """A published number as the thesis prints it (no added decimals)."""
    value = float(value)
    return str(int(value)) if value.is_integer() else f"{value:g}"


def format_percent(fraction):
    return DASH if fraction is None else f"{100 * fraction:.2f} %"


def finite(values):
    return [v for v in values if not math.isnan(v)]


def format_interval(interval, note, digits=None):
    """"estimate [low, high]" of an rl_stats.Interval, or "estimate (note)" when it has no interval (fewer than 2
    runs); `digits` decimals, by default those of the estimate (decimals_for)."""
    digits = decimals_for(interval.estimate) if digits is None else digits
    text = _fixed(interval.estimate, digits)
    if interval.low is None:
        return f"{text} ({note})"
    return f"{text} [{_fixed(interval.low, digits)}, {_fixed(interval.high, digits)}]"


def runs_phrase(count):
    return f"{count} run" + ("" if count == 1 else "s")


class Statistics:
    """rl_stats (it needs numpy) and the bootstrap's settings; without numpy, one warning and a note in each section
    that would have shown statistics."""

    def __init__(self):
        try:
            import rl_stats
            self.module = rl_stats
            self.resamples, self.seed = rl_stats.BOOTSTRAP_RESAMPLES, rl_stats.BOOTSTRAP_SEED
            self.error = None
        except ImportError as error:
            self.module, self.resamples, self.seed, self.error = None, None, None, error
        self.warned = False

    def options(self):
        return {"resamples": self.resamples, "seed": self.seed}

    def available(self):
        if self.module is None and not self.warned:
            self.warned = True
            warn(f"numpy is not available to {sys.executable} ({self.error}); the statistics over runs are left out "
                 "(on Debian: apt-get install python3-numpy)")
        return self.module is not None

    def for_section(self, section):
        """rl_stats, or None after saying in the section why there are no statistics."""
        if not self.available():
            section.text("*(statistics over runs not computed: numpy is not available)*")
        return self.module


# ---------------------------------------------------------------------------------------------------------
# Reading and checking experiment.json

def describe(value):
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def get(obj, key, kind, path, where, required=True, default=None):
    """obj[key] checked against `kind` ("str", "int", "number", "list", "object", "bool"); the error
    names the file and the field (`where`)."""
    if key not in obj:
        if required:
            fail(f"{path}: field \"{where}\" is missing")
        return default
    value = obj[key]
    checks = {
        "str": lambda v: isinstance(v, str),
        "int": lambda v: isinstance(v, int) and not isinstance(v, bool),
        "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
        "list": lambda v: isinstance(v, list),
        "object": lambda v: isinstance(v, dict),
        "bool": lambda v: isinstance(v, bool),
    }
    names = {"str": "a string", "int": "an integer", "number": "a number", "list": "a list",
             "object": "an object", "bool": "true or false"}
    if not checks[kind](value):
        fail(f"{path}: field \"{where}\" must be {names[kind]} (got {describe(value)})")
    return value


def string_list(items, path, where, empty_note=""):
    """`items` after checking that it holds non-empty strings and is not empty."""
    for i, item in enumerate(items):
        if not isinstance(item, str) or not item:
            fail(f"{path}: field \"{where}[{i}]\" must be a non-empty string (got {describe(item)})")
    if not items:
        fail(f"{path}: field \"{where}\" is empty{empty_note}")
    return items


def read_json(path, what):
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except FileNotFoundError:
        fail(f"{path} does not exist ({what})")
    except json.JSONDecodeError as error:
        fail(f"{path} is not valid JSON: {error}")
    except OSError as error:
        fail(f"cannot read {path}: {error}")
    if not isinstance(data, dict):
        fail(f"{path}: expected a JSON object at the top level (got {describe(data)})")
    return data


def load_experiment(directory):
    path = os.path.join(directory, "experiment.json")
    data = read_json(path, "the experiment runner writes it; is this an experiment directory?")
    if get(data, "format", "str", path, "format") != "mapg.experiment":
        fail(f"{path}: field \"format\" must be \"mapg.experiment\" (got {describe(data['format'])})")
    # Version 2 (the runner of version 2 experiment files) adds each agent's settings and the runs' arguments;
    # what this script reads is the same in both.
    if get(data, "version", "int", path, "version") not in (1, 2):
        fail(f"{path}: field \"version\" is {data['version']}; this script reads versions 1 and 2")
    exp = {
        "path": path,
        "name": get(data, "name", "str", path, "name"),
        "size": get(data, "size", "str", path, "size", required=False, default="?"),
        "title": get(data, "title", "str", path, "title", required=False),
        "description": get(data, "description", "str", path, "description", required=False, default=""),
        "steps": get(data, "steps", "int", path, "steps"),
    }
    exp["title"] = exp["title"] or exp["name"]

    envs = exp["envs"] = string_list(get(data, "envs", "list", path, "envs"), path, "envs")

    agents = []
    for i, agent in enumerate(get(data, "agents", "list", path, "agents")):
        where = f"agents[{i}]"
        if not isinstance(agent, dict):
            fail(f"{path}: field \"{where}\" must be an object (got {describe(agent)})")
        label = get(agent, "label", "str", path, f"{where}.label")
        if any(a["label"] == label for a in agents):
            fail(f"{path}: field \"{where}.label\" repeats the label {label!r} (labels must be unique)")
        heads = get(agent, "heads", "int", path, f"{where}.heads", required=False, default=1)
        if heads < 1:
            fail(f"{path}: field \"{where}.heads\" must be >= 1 (got {heads})")
        agents.append({"label": label, "algo": get(agent, "algo", "str", path, f"{where}.algo"),
                       "heads": heads})
    if not agents:
        fail(f"{path}: field \"agents\" is empty")
    exp["agents"] = agents
    labels = [a["label"] for a in agents]

    seeds = get(data, "seeds", "list", path, "seeds")
    for i, seed in enumerate(seeds):
        if not isinstance(seed, int) or isinstance(seed, bool):
            fail(f"{path}: field \"seeds[{i}]\" must be an integer (got {describe(seed)})")
    if not seeds:
        fail(f"{path}: field \"seeds\" is empty")
    exp["seeds"] = seeds

    evaluation = get(data, "evaluation", "object", path, "evaluation")
    exp["eval_episodes"] = get(evaluation, "episodes", "int", path, "evaluation.episodes", required=False)
    samplers = get(evaluation, "samplers", "list", path, "evaluation.samplers")
    exp["samplers"] = string_list(samplers, path, "evaluation.samplers",
                                  " (the first sampler is the primary evaluation)")

    runs = []
    for i, run in enumerate(get(data, "runs", "list", path, "runs")):
        where = f"runs[{i}]"
        if not isinstance(run, dict):
            fail(f"{path}: field \"{where}\" must be an object (got {describe(run)})")
        entry = {"id": get(run, "id", "str", path, f"{where}.id"),
                 "env": get(run, "env", "str", path, f"{where}.env"),
                 "agent": get(run, "agent", "str", path, f"{where}.agent"),
                 "seed": get(run, "seed", "int", path, f"{where}.seed"),
                 "dir": os.path.join(directory, get(run, "dir", "str", path, f"{where}.dir"))}
        if entry["env"] not in envs:
            fail(f"{path}: field \"{where}.env\" is {entry['env']!r}, which is not in \"envs\" {envs}")
        if entry["agent"] not in labels:
            fail(f"{path}: field \"{where}.agent\" is {entry['agent']!r}, which is not an agent label {labels}")
        runs.append(entry)
    exp["runs"] = runs

    reports = []
    for i, report in enumerate(get(data, "reports", "list", path, "reports")):
        reports.append(check_report(report, i, path, labels, seeds, envs))
    exp["reports"] = reports
    return exp


def check_comparison(entry, path, where, labels, required):
    """A probability-of-improvement comparison's "baseline" (an agent label) and "compare" (agent labels)."""
    baseline = get(entry, "baseline", "str", path, f"{where}.baseline", required=required)
    if baseline is not None and baseline not in labels:
        fail(f"{path}: field \"{where}.baseline\" is {baseline!r}, which is not an agent label {labels}")
    compare = get(entry, "compare", "list", path, f"{where}.compare", required=required)
    if compare is not None:
        for label in string_list(compare, path, f"{where}.compare"):
            if label not in labels:
                fail(f"{path}: field \"{where}.compare\" names {label!r}, which is not an agent label {labels}")
        if required and not [label for label in compare if label != baseline]:
            fail(f"{path}: field \"{where}.compare\" must name an agent other than the baseline {baseline!r}")


def check_report(report, i, path, labels, seeds, envs):
    where = f"reports[{i}]"
    if not isinstance(report, dict):
        fail(f"{path}: field \"{where}\" must be an object (got {describe(report)})")
    kind = get(report, "kind", "str", path, f"{where}.kind")
    if kind not in KINDS:
        fail(f"{path}: field \"{where}.kind\" is {kind!r}; known kinds: {', '.join(KINDS)}")
    get(report, "title", "str", path, f"{where}.title", required=False)
    if kind in ("score_table", "box_plot"):
        metric = get(report, "metric", "str", path, f"{where}.metric", required=False, default="return")
        if metric not in ("return", "distance"):
            fail(f"{path}: field \"{where}.metric\" must be \"return\" or \"distance\" (got {metric!r})")
    if kind == "score_table":
        thesis = get(report, "thesis", "object", path, f"{where}.thesis", required=False, default={})
        for env, cells in thesis.items():
            if not isinstance(cells, dict):
                fail(f"{path}: field \"{where}.thesis.{env}\" must be an object of agent label -> "
                     f"[mean, three_sigma] (got {describe(cells)})")
            for label, cell in cells.items():
                ok = cell is None or (isinstance(cell, list) and len(cell) in (1, 2) and all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) for x in cell))
                if not ok:
                    fail(f"{path}: field \"{where}.thesis.{env}.{label}\" must be [mean, three_sigma], [mean] or null "
                         f"(got {describe(cell)})")
        names = get(report, "thesis_env_names", "object", path, f"{where}.thesis_env_names",
                    required=False, default={})
        for env, name in names.items():
            if not isinstance(name, str):
                fail(f"{path}: field \"{where}.thesis_env_names.{env}\" must be a string (got {describe(name)})")
        check_comparison(report, path, where, labels, required=False)
        comparisons = get(report, "comparisons", "list", path, f"{where}.comparisons", required=False)
        if comparisons is not None:
            if "baseline" in report or "compare" in report:
                fail(f"{path}: field \"{where}.comparisons\" replaces \"baseline\" and \"compare\"; give either "
                     "the list or those two, not both")
            if not comparisons:
                fail(f"{path}: field \"{where}.comparisons\" must list at least one comparison")
            for j, comparison in enumerate(comparisons):
                if not isinstance(comparison, dict):
                    fail(f"{path}: field \"{where}.comparisons[{j}]\" must be an object with \"baseline\" and "
                         f"\"compare\" (got {describe(comparison)})")
                check_comparison(comparison, path, f"{where}.comparisons[{j}]", labels, required=True)
        normalization = get(report, "normalization", "object", path, f"{where}.normalization", required=False,
                            default={})
        for env, bounds in normalization.items():
            ok = isinstance(bounds, list) and len(bounds) == 2 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in bounds) and bounds[0] != bounds[1]
            if not ok:
                fail(f"{path}: field \"{where}.normalization.{env}\" must be [low, high], two different numbers "
                     f"(got {describe(bounds)})")
    if kind == "learning_curves":
        statistic = get(report, "statistic", "str", path, f"{where}.statistic", required=False, default="mean")
        if statistic not in ("mean", "iqm"):
            fail(f"{path}: field \"{where}.statistic\" must be \"mean\" or \"iqm\" (got {statistic!r})")
    if kind in ("trace", "spread_curve"):
        label = get(report, "agent", "str", path, f"{where}.agent")
        if label not in labels:
            fail(f"{path}: field \"{where}.agent\" is {label!r}, which is not an agent label {labels}")
        env = get(report, "env", "str", path, f"{where}.env", required=False)
        if env is not None and env not in envs:
            fail(f"{path}: field \"{where}.env\" is {env!r}, which is not in \"envs\" {envs}")
    if kind == "saturation_table":
        steps = get(report, "steps", "list", path, f"{where}.steps")
        if not steps or not all(isinstance(s, int) and not isinstance(s, bool) and s > 0 for s in steps):
            fail(f"{path}: field \"{where}.steps\" must be a non-empty list of positive step counts "
                 f"(got {describe(steps)})")
    if kind == "trace":
        seed = get(report, "seed", "int", path, f"{where}.seed", required=False, default=seeds[0])
        if seed not in seeds:
            fail(f"{path}: field \"{where}.seed\" is {seed}, which is not in \"seeds\" {seeds}")
    return report


# ---------------------------------------------------------------------------------------------------------
# Reading the runs

class Data:
    """The runs' files, read on demand and cached; records missing runs and missing files."""

    def __init__(self, exp, stats):
        self.exp = exp
        self.csv_cache = {}
        self.problems = []  # (run id, text) of files that are absent but not required to be
        self.stats = stats
        for run in exp["runs"]:
            self.load_summary(run)

    def load_summary(self, run):
        path = os.path.join(run["dir"], "summary.json")
        run["summary"] = None
        if not os.path.exists(path):
            run["status"] = "missing"
            run["reason"] = "no summary.json (not run or not finished)"
            return
        summary = read_json(path, "a run's summary")
        if get(summary, "format", "str", path, "format") != "mapg.train.summary":
            fail(f"{path}: field \"format\" must be \"mapg.train.summary\" (got {describe(summary['format'])})")
        status = get(summary, "status", "str", path, "status")
        if status != "complete":
            run["status"] = "incomplete"
            run["reason"] = f"summary.json has status {status!r}"
            return
        for i, evaluation in enumerate(get(summary, "evaluations", "list", path, "evaluations")):
            if not isinstance(evaluation, dict):
                fail(f"{path}: field \"evaluations[{i}]\" must be an object (got {describe(evaluation)})")
            get(evaluation, "sampler", "str", path, f"evaluations[{i}].sampler")
            get(evaluation, "file", "str", path, f"evaluations[{i}].file")
        run["status"] = "complete"
        run["summary"] = summary
        run["summary_path"] = path

    def note(self, run, text):
        if (run["id"], text) not in self.problems:
            self.problems.append((run["id"], text))

    def runs(self, env=None, agent=None, seed=None, complete=True):
        return [r for r in self.exp["runs"]
                if (env is None or r["env"] == env) and (agent is None or r["agent"] == agent)
                and (seed is None or r["seed"] == seed) and (not complete or r["status"] == "complete")]

    def table(self, path, required):
        """The columns of a CSV file as {name: [float]}; an absent file gives None, a missing column or a
        value that is not a number (nan allowed) is an error naming the file."""
        if path in self.csv_cache:
            columns = self.csv_cache[path]
        else:
            if not os.path.exists(path):
                return None
            try:
                with open(path, newline="", encoding="utf-8") as handle:
                    reader = csv.reader(handle)
                    header = next(reader, None)
                    if header is None:
                        fail(f"{path} is empty (expected a header line)")
                    header = [name.strip() for name in header]
                    columns = {name: [] for name in header}
                    for line, row in enumerate(reader, start=2):
                        if not row:
                            continue
                        if len(row) != len(header):
                            fail(f"{path}, line {line}: {len(row)} fields, the header has {len(header)}")
                        for name, text in zip(header, row):
                            try:
                                columns[name].append(BOOLEANS[text] if text in BOOLEANS else float(text))
                            except ValueError:
                                fail(f"{path}, line {line}: column {name} is not a number ({text!r})")
            except OSError as error:
                fail(f"cannot read {path}: {error}")
            self.csv_cache[path] = columns
        missing = [name for name in required if name not in columns]
        if missing:
            fail(f"{path}: no column {', '.join(missing)} (columns: {', '.join(columns)})")
        return columns

    def eval_path(self, run, sampler):
        for evaluation in run["summary"]["evaluations"]:
            if evaluation["sampler"] == sampler:
                return os.path.join(run["dir"], evaluation["file"])
        if sampler == self.exp["samplers"][0]:
            return os.path.join(run["dir"], "eval.csv")
        return os.path.join(run["dir"], "eval-" + sampler.replace(":", "-") + ".csv")

    def eval_column(self, run, sampler, column):
        """Finite per-episode values of `column` of one run's evaluation with `sampler`, or None."""
        path = self.eval_path(run, sampler)
        columns = self.table(path, ["return", column])
        if columns is None:
            self.note(run, f"no {os.path.basename(path)} (evaluation with sampler {sampler})")
            return None
        return finite(columns[column])

    def pooled(self, env, agent, sampler, column):
        """(values pooled over seeds, seeds with values, seeds expected) of one cell."""
        expected = len(self.runs(env, agent, complete=False))
        values, used = [], 0
        for run in self.runs(env, agent):
            run_values = self.eval_column(run, sampler, column)
            if run_values:
                values.extend(run_values)
                used += 1
        return values, used, expected

    def run_scores(self, env, agent, sampler, column):
        """(scores, runs expected) of one cell: a run's score is the mean of its finite per-episode values of
        `column`; runs without any are left out."""
        expected = len(self.runs(env, agent, complete=False))
        scores = []
        for run in self.runs(env, agent):
            values = self.eval_column(run, sampler, column)
            if values:
                scores.append(mean_sigma(values)[0])
        return scores, expected

    def episodes(self, run, columns):
        path = os.path.join(run["dir"], "episodes.csv")
        table = self.table(path, ["end_step"] + columns)
        if table is None:
            self.note(run, "no episodes.csv")
        return table


def run_samplers(runs):
    """The samplers the runs were evaluated with, in the order of their summaries (agents may differ)."""
    samplers = []
    for run in runs:
        for evaluation in run["summary"]["evaluations"]:
            if evaluation["sampler"] not in samplers:
                samplers.append(evaluation["sampler"])
    return samplers


def episode_ends(report, data, figures):
    """Per env, agent and sampler: how the evaluation episodes ended (summary.json's end_reasons), with the
    distance raced, the laps and the share of braking steps where eval*.csv has them."""
    exp = data.exp
    section = Section(report.get("title") or "How the evaluation episodes ended")
    section.text("Every evaluation sampler of every agent, pooled over seeds: the distance raced (m, mean "
                 f"{PM} 3\u03c3 over episodes), the laps completed and the share of steps with the brake pedal down "
                 "(means over episodes), and the share of episodes that ended off the track, facing backwards, "
                 "stuck or at the time limit.")
    header = ["Environment", "Agent", "Sampler", "Episodes", "Distance", "Laps", "Braking", *END_REASONS]
    rows = []
    for env in exp["envs"]:
        for agent in exp["agents"]:
            runs = data.runs(env, agent["label"])
            for sampler in run_samplers(runs):
                counts = dict.fromkeys(END_REASONS, 0)
                columns = {"distance": [], "laps": [], "braking_share": []}
                for run in runs:
                    for evaluation in run["summary"]["evaluations"]:
                        if evaluation["sampler"] == sampler:
                            for reason, count in evaluation.get("end_reasons", {}).items():
                                counts[reason] = counts.get(reason, 0) + count
                    path = data.eval_path(run, sampler)
                    table = data.table(path, ["return"])
                    if table is None:
                        data.note(run, f"no {os.path.basename(path)} (evaluation with sampler {sampler})")
                        continue
                    for name, values in columns.items():
                        values.extend(finite(table.get(name, [])))
                total = sum(counts.values())
                laps, braking = columns["laps"], columns["braking_share"]
                rows.append([env, agent["label"], f"`{sampler}`", str(total), format_pm(columns["distance"]),
                             format_value(math.fsum(laps) / len(laps)) if laps else DASH,
                             format_percent(math.fsum(braking) / len(braking) if braking else None)]
                            + [format_percent(counts[r] / total) if total else DASH for r in END_REASONS])
    if not rows:
        section.text("*(no complete run)*")
        return section
    section.table(header, rows)
    return section


def seeds_note(used, expected):
    return "" if used == expected or used == 0 else f" ({used} of {expected} seeds)"


# ---------------------------------------------------------------------------------------------------------
# Markdown

def cell_text(text):
    return str(text).replace("|", "\\|")


def markdown_table(header, rows):
    lines = ["| " + " | ".join(cell_text(h) for h in header) + " |",
             "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell_text(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


class Section:
    def __init__(self, title):
        self.title = title
        self.parts = []   # Markdown blocks
        self.tables = []  # the tables also printed to stdout

    def text(self, text):
        self.parts.append(text)

    def table(self, header, rows, caption=None):
        table = markdown_table(header, rows)
        self.parts.append(table)
        self.tables.append((caption or self.title, table))


# ---------------------------------------------------------------------------------------------------------
# Figures

class Figures:
    """Lazy matplotlib, unique file names under the figures directory, atomic writes."""

    def __init__(self, directory, prefix, enabled):
        self.directory = directory
        self.prefix = re.sub(r"[^A-Za-z0-9._-]+", "-", prefix).strip("-") or "experiment"
        self.enabled = enabled
        self.plt = None
        self.tried = False
        self.used = set()
        self.reason = "figures not drawn (--no-figures)"

    def pyplot(self):
        if not self.enabled:
            return None
        if not self.tried:
            self.tried = True
            try:
                import matplotlib
                matplotlib.use("Agg")
                import matplotlib.pyplot as plt
                self.plt = plt
            except ImportError as error:
                warn(f"matplotlib is not available to {sys.executable} ({error}); writing the tables only "
                     "(on Debian: apt-get install python3-matplotlib)")
                self.reason = "figure not drawn (matplotlib is not available)"
        return self.plt

    def name(self, suffix):
        base = f"{self.prefix}-{suffix}"
        name, count = base, 1
        while name in self.used:
            count += 1
            name = f"{base}-{count}"
        self.used.add(name)
        return name + ".png"

    def pyplot_for(self, section):
        """matplotlib.pyplot for a figure of `section`, or None after saying in the section why it has none."""
        plt = self.pyplot()
        if plt is None:
            section.text(f"*({self.reason})*")
        return plt

    def save(self, figure, name):
        os.makedirs(self.directory, exist_ok=True)
        output = os.path.join(self.directory, name)
        try:
            save_figure(figure, output)
        except OSError as error:
            fail(f"cannot write {output}: {error}")
        finally:
            self.plt.close(figure)
        return output


def episodes_phrase(exp):
    """"over the 100 evaluation episodes of each of 3 seeds, pooled" (what a score cell summarises)."""
    seeds = len(exp["seeds"])
    episodes = exp.get("eval_episodes")
    per_seed = f"the {episodes} evaluation episodes" if episodes else "the evaluation episodes"
    return f"over {per_seed} of each of {seeds} seeds, pooled" if seeds > 1 else f"over {per_seed} of 1 seed"


def publish(section, figures, figure, kind):
    """Saves `figure` as the next figure of `kind` and links it from `section`."""
    name = figures.name(kind)
    figures.save(figure, name)
    link_figure(section, name, section.title)


def link_figure(section, name, caption):
    section.text(f"![{caption}](figures/{name})")


def grid(plt, panels, width=5.0, height=3.6):
    columns = min(panels, 3)
    rows = (panels + columns - 1) // columns
    figure, axes = plt.subplots(rows, columns, figsize=(width * columns, height * rows), dpi=110, squeeze=False)
    flat = [a for row in axes for a in row]
    for extra in flat[panels:]:
        extra.set_visible(False)
    return figure, flat[:panels]


def binned_runs(series, bins=CURVE_BINS):
    """Per-seed curves on common bins: `series` is a list (one per seed) of (steps, values). The step axis is cut
    into at most `bins` equal bins (fewer when a seed has fewer points) and each seed's mean per bin is taken.
    Returns (x, columns): the bins' centres and, for each, every seed's mean (None where a seed has no value);
    bins without any value are left out."""
    series = [(s, v) for s, v in series if s]
    if not series:
        return [], []
    top = max(max(steps) for steps, _ in series)
    count = max(1, min(bins, min(len(steps) for steps, _ in series)))
    width = top / count if top > 0 else 1.0
    per_seed = []
    for steps, values in series:
        sums, counts = [0.0] * count, [0] * count
        for step, value in zip(steps, values):
            if math.isnan(value):
                continue
            index = min(count - 1, max(0, math.ceil(step / width) - 1))  # bins are (k w, (k+1) w]
            sums[index] += value
            counts[index] += 1
        per_seed.append([s / c if c else None for s, c in zip(sums, counts)])
    x, columns = [], []
    for index in range(count):
        column = [seed[index] for seed in per_seed]
        if any(value is not None for value in column):
            x.append((index + 0.5) * width)
            columns.append(column)
    return x, columns


def binned(series, bins=CURVE_BINS):
    """Seed-averaged curve (binned_runs): the mean, min and max over the seeds with a value in each bin.
    Returns (x, mean, low, high, seeds)."""
    x, columns = binned_runs(series, bins)
    mean, low, high, seeds = [], [], [], []
    for column in columns:
        values = [value for value in column if value is not None]
        mean.append(math.fsum(values) / len(values))
        low.append(min(values))
        high.append(max(values))
        seeds.append(len(values))
    return x, mean, low, high, seeds


# ---------------------------------------------------------------------------------------------------------
# The report kinds

def metric_column(report):
    return report.get("metric", "return")


def primary_evaluation(report, data):
    """What the score table and the box plot show: the report's metric, the primary sampler (the experiment's first)
    and the agents' labels, in the experiment's order."""
    exp = data.exp
    return metric_column(report), exp["samplers"][0], [a["label"] for a in exp["agents"]]


def score_table(report, data, figures):
    exp = data.exp
    metric, primary, labels = primary_evaluation(report, data)
    section = Section(report.get("title") or f"Scores ({metric}, mean {PM} 3\u03c3)")
    thesis = report.get("thesis", {})
    env_names = report.get("thesis_env_names", {})
    what = "distance raced (m)" if metric == "distance" else "return"
    section.text(f"Mean {PM} 3\u03c3 of the per-episode {what} of the primary evaluation (sampler `{primary}`), "
                 f"{episodes_phrase(exp)}"
                 + ("; the row marked *thesis* gives the published numbers" if thesis else "") + ".")
    rows = []
    for env in exp["envs"]:
        row = [env]
        for label in labels:
            values, used, expected = data.pooled(env, label, primary, metric)
            row.append(format_pm(values) + seeds_note(used, expected))
        rows.append(row)
        if thesis:
            published = thesis.get(env, {})
            rows.append([f"{env_names.get(env, env)} (thesis)"] + [thesis_text(published.get(label))
                                                                    for label in labels])
    section.table(["Environment"] + labels, rows)

    section.text(f"Per seed: the mean {what} of each seed's evaluation episodes.")
    seed_rows = []
    for env in exp["envs"]:
        for label in labels:
            row = [env, label]
            for seed in exp["seeds"]:
                runs = data.runs(env, label, seed)
                values = data.eval_column(runs[0], primary, metric) if runs else None
                row.append(format_value(mean_sigma(values)[0]) if values else DASH)
            seed_rows.append(row)
    section.table(["Environment", "Agent"] + [f"seed {s}" for s in exp["seeds"]], seed_rows,
                  caption=section.title + " \u2014 per seed")

    stats = data.stats.for_section(section)
    if stats is not None:
        scores = {(env, label): data.run_scores(env, label, primary, metric)
                  for env in exp["envs"] for label in labels}
        if not any(values for values, _ in scores.values()):
            section.text(f"*(no statistics over runs: no run has a value of the {what})*")
            return section
        run_statistics(report, data, section, stats, scores, what)
        improvement(report, data, section, stats, scores)
        normalized_statistics(report, data, section, stats, scores)
    return section


def thesis_text(cell):
    """A thesis cell, [mean, 3σ] or [mean] (published without a spread, the TORCS distances of §5.3.2), or None."""
    if cell is None:
        return DASH
    if len(cell) == 1:
        return format_given(cell[0])
    return f"{format_given(cell[0])} {PM} {format_given(cell[1])}"


def runs_text(count, expected):
    return str(count) if count == expected else f"{count} of {expected}"


def against_thesis(interval, cell):
    """Where the runs' mean stands against the thesis's mean: "above" or "below" when its whole 95 % interval lies
    on that side, "within the CI" when the interval holds the thesis's mean, None without an interval (fewer than 2
    runs) or without a published number."""
    if cell is None or interval is None or interval.low is None:
        return None
    if interval.low > cell[0]:
        return "above"
    if interval.high < cell[0]:
        return "below"
    return "within the CI"


def run_statistics(report, data, section, stats, scores, what):
    """The mean and IQM over runs, each with its bootstrap interval, beside the thesis's mean ± 3σ and where the
    mean stands against it."""
    exp = data.exp
    labels = [a["label"] for a in exp["agents"]]
    thesis = report.get("thesis", {})
    options = data.stats.options()
    section.text(f"Over runs: a run's score is the mean {what} of its evaluation episodes. The mean and the "
                 "interquartile mean (IQM, the mean of the middle 50 % of the runs' scores) of the scores, each with "
                 f"a 95 % percentile bootstrap confidence interval over the runs ({data.stats.resamples} resamples), "
                 "printed as estimate [low, high]; with 1 run there is no interval"
                 + (f". Beside them are the thesis's mean {PM} 3\u03c3 of the per-episode {what}, for comparison, "
                    "and where the mean over runs stands against the thesis's mean: above or below it when its whole "
                    "interval is, within the CI when the interval holds it" if thesis else "") + ".")
    rows = []
    standing = {where: [] for where in ("above", "below", "within the CI")}  # -> the cells that stand there
    for env in exp["envs"]:
        for label in labels:
            values, expected = scores[(env, label)]
            row = [env, label, runs_text(len(values), expected)]
            mean = None
            if values:
                note = runs_phrase(len(values))
                mean = stats.mean_ci(values, **options)
                row += [format_interval(mean, note), format_interval(stats.iqm_ci(values, **options), note)]
            else:
                row += [DASH, DASH]
            if thesis:
                cell = thesis.get(env, {}).get(label)
                where = against_thesis(mean, cell)
                row += [thesis_text(cell), where or DASH]
                if where:
                    standing[where].append(f"{env} {label}")
            rows.append(row)
    section.table(["Environment", "Agent", "Runs", "Mean [95 % CI]", "IQM [95 % CI]"]
                  + ([f"Thesis mean {PM} 3\u03c3", "Against the thesis's mean"] if thesis else []), rows,
                  caption=section.title + " \u2014 mean and IQM over runs")
    counted = sum(len(cells) for cells in standing.values())
    if counted:
        section.text(f"Against the thesis's mean, of the {counted} cells with an interval: "
                     + "; ".join(f"{len(cells)} {where}" + (f" ({', '.join(cells)})" if cells else "")
                                 for where, cells in standing.items()) + ".")


def improvement_comparisons(report, exp):
    """[(baseline, compared)]: the report's "comparisons", or one comparison of the report's "baseline" (or the first
    DDPG agent) with its "compare" agents (or the MAPG agents); the baseline is never among the compared."""
    comparisons = report.get("comparisons")
    if comparisons is None:
        baseline = report.get("baseline")
        if baseline is None:
            baseline = next((a["label"] for a in exp["agents"] if a["algo"] == "ddpg"), None)
        compared = report.get("compare")
        if compared is None:
            compared = [a["label"] for a in exp["agents"] if a["algo"] == "mapg"]
        comparisons = [{"baseline": baseline, "compare": compared}]
    return [(c["baseline"], [label for label in c["compare"] if label != c["baseline"]]) for c in comparisons]


def improvement(report, data, section, stats, scores):
    """One table of P(X > Y) per comparison: each compared agent over the baseline, per env and averaged over the
    envs."""
    for baseline, compared in improvement_comparisons(report, data.exp):
        improvement_table(baseline, compared, data, section, stats, scores)


def improvement_table(baseline, compared, data, section, stats, scores):
    exp = data.exp
    envs = exp["envs"]
    if baseline is None or not compared:
        section.text("*(no probability of improvement: " + ("no DDPG agent to compare with; name one with "
                     "\"baseline\"" if baseline is None else "no agent to compare with the baseline; name them "
                     "with \"compare\"") + ")*")
        return
    options = data.stats.options()
    section.text(f"Probability of improvement over {baseline}: P(X > Y) is the probability that a run of the agent "
                 f"scores higher than a run of {baseline} on the same environment (the Mann\u2013Whitney U statistic "
                 "divided by n\u00b7m, ties counting \u00bd), per environment and averaged over the environments, "
                 "with a 95 % stratified bootstrap interval (each agent's runs resampled within each environment). "
                 "0.5 means neither is ahead; an interval above 0.5 says the agent's runs beat the baseline's more "
                 "often than not.")
    rows = []
    for label in compared:
        row, xs, ys, single = [label], [], [], []
        for env in envs:
            x, y = scores[(env, label)][0], scores[(env, baseline)][0]
            if not x or not y:
                row.append(DASH)
                continue
            xs.append(x)
            ys.append(y)
            if min(len(x), len(y)) < 2:
                single.append(env)
            interval = stats.probability_of_improvement_ci([x], [y], **options)
            row.append(format_interval(interval, f"{len(x)} vs {runs_phrase(len(y))}", digits=2))
        if xs:
            interval = stats.probability_of_improvement_ci(xs, ys, **options)
            text = format_interval(interval, "no interval: 1 run on " + ", ".join(single), digits=2)
            row.append(text + ("" if len(xs) == len(envs) else f" ({len(xs)} of {len(envs)} environments)"))
        else:
            row.append(DASH)
        rows.append(row)
    section.table([f"P(X > {baseline})"] + envs + ["Mean over environments"], rows,
                  caption=section.title + f" \u2014 probability of improvement over {baseline}")


def normalized_statistics(report, data, section, stats, scores):
    """With "normalization": the mean and IQM of the normalised scores pooled over the envs (stratified bootstrap)."""
    bounds = report.get("normalization")
    if not bounds:
        return
    exp = data.exp
    envs = [env for env in exp["envs"] if env in bounds]
    if not envs:
        section.text("*(\"normalization\" names none of the experiment's environments)*")
        return
    options = data.stats.options()
    section.text("Over environments: each run's score normalised as (score \u2212 low) / (high \u2212 low) with the "
                 "report's \"normalization\" [low, high] of its environment (" + ", ".join(envs) + "), then the mean "
                 "and the IQM of all the runs' normalised scores, with a 95 % stratified bootstrap interval (the runs "
                 "resampled within each environment).")
    rows = []
    for agent in exp["agents"]:
        label = agent["label"]
        normalized, single = [], []
        for env in envs:
            low, high = bounds[env]
            values = scores[(env, label)][0]
            if values:
                normalized.append([(v - low) / (high - low) for v in values])
                if len(values) < 2:
                    single.append(env)
        row = [label, runs_text(len(normalized), len(envs))]
        if normalized:
            note = "no interval: 1 run on " + ", ".join(single)
            row += [format_interval(stats.pooled_ci(normalized, stats.mean, **options), note, digits=2),
                    format_interval(stats.pooled_ci(normalized, stats.iqm, **options), note, digits=2)]
        else:
            row += [DASH, DASH]
        rows.append(row)
    section.table(["Agent", "Environments", "Normalised mean [95 % CI]", "Normalised IQM [95 % CI]"], rows,
                  caption=section.title + " \u2014 normalised scores over environments")


def box_plot(report, data, figures):
    exp = data.exp
    metric, primary, labels = primary_evaluation(report, data)
    section = Section(report.get("title") or f"Box plot of the evaluation {metric}")
    cells = {(env, label): data.pooled(env, label, primary, metric) for env in exp["envs"] for label in labels}
    plt = figures.pyplot_for(section)
    if plt is None:
        return section
    figure, axes = grid(plt, len(exp["envs"]))
    for ax, env in zip(axes, exp["envs"]):
        values = [cells[(env, label)][0] for label in labels]
        positions = [i + 1 for i, v in enumerate(values) if v]
        if positions:
            ax.boxplot([v for v in values if v], positions=positions, widths=0.6)
        ax.set_xticks(range(1, len(labels) + 1))
        ax.set_xticklabels([label if values[i] else f"{label}\n(no data)" for i, label in enumerate(labels)],
                           rotation=20, fontsize="small")
        ax.set_xlim(0.4, len(labels) + 0.6)
        ax.set_title(env)
        ax.set_ylabel("distance (m)" if metric == "distance" else "evaluation return")
        ax.grid(True, axis="y", alpha=0.3)
    figure.suptitle(section.title)
    figure.tight_layout()
    publish(section, figures, figure, "box")
    section.text(f"Per-episode {metric} of the primary evaluation (sampler `{primary}`), pooled over seeds; "
                 "one panel per environment, one box per agent.")
    return section


def agent_series(data, env, label, column):
    """(end steps, values of `column`) of episodes.csv, for each complete run of the agent on the env."""
    series = []
    for run in data.runs(env, label):
        table = data.episodes(run, [column])
        if table is not None:
            series.append((table["end_step"], table[column]))
    return series


def agent_curve(data, env, label, column):
    """An agent's curve of an episodes.csv `column` over its seeds: agent_curve_of its runs' series."""
    return agent_curve_of(data, agent_series(data, env, label, column))


def agent_curve_of(data, series):
    """A curve over seeds of `series` (one (steps, values) per seed), as binned() gives it, but with the band of the
    learning curves where numpy is there: the 95 % percentile bootstrap interval of the mean over the seeds in each
    bin. Without numpy the band stays the seeds' min and max (curve_band_text says which)."""
    x, mean, low, high, seeds = binned(series)
    if data.stats.available() and x:
        _, columns = binned_runs(series)
        runs = [[math.nan if v is None else v for v in run] for run in zip(*columns)]
        _, low, high = data.stats.module.curve_bands(runs, "mean", **data.stats.options())
        low, high = [float(v) for v in low], [float(v) for v in high]
    return x, mean, low, high, seeds


def curve_band_text(data):
    """What the band of agent_curve's curves is."""
    if data.stats.available():
        return (f"the band is the 95 % percentile bootstrap interval of the mean over the seeds in each bin "
                f"({data.stats.resamples} resamples; with 2 or more seeds)")
    return "the band spans the seeds' min and max (numpy is not available for the bootstrap)"


def learning_curves(report, data, figures):
    exp = data.exp
    section = Section(report.get("title") or "Learning curves")
    labels = [a["label"] for a in exp["agents"]]
    statistic = report.get("statistic", "mean")
    stats = data.stats.module if data.stats.available() else None
    curves = {}
    for env in exp["envs"]:
        for label in labels:
            x, columns = binned_runs(agent_series(data, env, label, "return"))
            seeds = [sum(value is not None for value in column) for column in columns]
            estimate = [math.fsum(v for v in column if v is not None) / count for column, count in zip(columns, seeds)]
            low = high = None
            if stats is not None and x:
                runs = [[math.nan if v is None else v for v in run] for run in zip(*columns)]
                bands = stats.curve_bands(runs, statistic, **data.stats.options())
                if statistic != "mean":
                    estimate = [float(v) for v in bands[0]]
                low, high = [float(v) for v in bands[1]], [float(v) for v in bands[2]]
            curves[(env, label)] = (x, estimate, low, high, seeds)
    name = "IQM" if statistic == "iqm" and stats is not None else "mean"
    if stats is not None:
        band = (f"the band is the 95 % percentile bootstrap interval of the {name} over the seeds in each bin "
                f"({data.stats.resamples} resamples; with 2 or more seeds)")
    else:
        band = "no band (numpy is not available for the bootstrap)"
    section.text("Training-episode return against environment step, in bins of the episodes' end step; "
                 f"the {name} over seeds, {band}. The " + ("tables give" if stats is not None else "table gives")
                 + " the last bin.")
    rows = []
    for env in exp["envs"]:
        rows.append([env] + [format_value(curves[(env, label)][1][-1]) if curves[(env, label)][1] else DASH
                             for label in labels])
    section.table(["Environment"] + labels, rows, caption=section.title + " \u2014 return in the last bin")
    if stats is not None:
        rows = []
        for env in exp["envs"]:
            for label in labels:
                x, estimate, low, high, seeds = curves[(env, label)]
                if not x:
                    rows.append([env, label, "0", DASH])
                    continue
                interval = stats.Interval(estimate[-1], None if math.isnan(low[-1]) else low[-1],
                                          None if math.isnan(high[-1]) else high[-1])
                rows.append([env, label, str(seeds[-1]), format_interval(interval, runs_phrase(seeds[-1]))])
        section.table(["Environment", "Agent", "Seeds in the last bin", f"Return, last bin, {name} [95 % CI]"], rows,
                      caption=section.title + " \u2014 last bin with its interval")
    plt = figures.pyplot_for(section)
    if plt is None:
        return section
    curve_figure(plt, section, figures, exp, curves, f"training return ({name} over seeds)", "curves")
    return section


def curve_figure(plt, section, figures, exp, curves, ylabel, kind):
    """One panel per env and in it one line per agent, with its band where 2 or more seeds have a value, published as
    the next figure of `kind`. `curves` maps (env, agent label) to (x, estimate, low, high, seeds); low is None for
    curves without a band."""
    figure, axes = grid(plt, len(exp["envs"]))
    for ax, env in zip(axes, exp["envs"]):
        for index, agent in enumerate(exp["agents"]):
            x, estimate, low, high, seeds = curves[(env, agent["label"])]
            if not x:
                continue
            color = f"C{index % 10}"
            ax.plot(x, estimate, color=color, linewidth=1.6, label=agent["label"])
            if low is not None and max(seeds) >= 2:
                ax.fill_between(x, low, high, color=color, alpha=0.2, linewidth=0)
        ax.set_title(env)
        ax.set_xlabel("environment step")
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    figure.suptitle(section.title)
    figure.tight_layout()
    publish(section, figures, figure, kind)


def format_over_runs(scores):
    """"mean ± σ" over runs' scores (population σ, as the TD3 paper gives its trials'), "mean (1 run)" for one."""
    if not scores:
        return DASH
    mean, sigma = mean_sigma(scores)
    digits = decimals_for(mean)
    if len(scores) == 1:
        return f"{_fixed(mean, digits)} (1 run)"
    return f"{_fixed(mean, digits)} {PM} {_fixed(sigma, digits)}"


def evaluation_curves(report, data, figures):
    """The noise-free evaluations during training (eval_curve.csv, train's evaluation.every): per env and agent the
    best evaluation of each run, which is the TD3 paper's measure (a maximum over training), beside the final
    evaluation, and the curves of those evaluations."""
    exp = data.exp
    section = Section(report.get("title") or "Evaluations during training")
    labels = [a["label"] for a in exp["agents"]]
    sampler = exp["samplers"][0]
    rows, curves = [], {}
    for env in exp["envs"]:
        for label in labels:
            best, final, series = [], [], []
            for run in data.runs(env, label):
                table = data.table(os.path.join(run["dir"], "eval_curve.csv"), ["step", "mean"])
                if table is None or not table["step"]:
                    data.note(run, "no evaluations during training (eval_curve.csv; train's evaluation.every)")
                    continue
                best.append(max(table["mean"]))
                series.append((table["step"], table["mean"]))
                returns = data.eval_column(run, sampler, "return")
                if returns:
                    final.append(mean_sigma(returns)[0])
            expected = len(data.runs(env, label, complete=False))
            rows.append([env, label, f"{len(best)} of {expected}", format_over_runs(best), format_over_runs(final)])
            curves[(env, label)] = agent_curve_of(data, series)
    section.text("From eval_curve.csv: the noise-free evaluations during training (`evaluation.every`). A run's best "
                 "evaluation is the highest mean return of those evaluations, the TD3 paper's measure (a maximum over "
                 "training, so optimistic); its final evaluation is the mean return of its evaluation after training "
                 f"(sampler `{sampler}`). Each is given as mean {PM} σ over the runs.")
    section.table(["Environment", "Agent", "Runs", f"Best evaluation during training, mean {PM} σ",
                   f"Final evaluation, mean {PM} σ"], rows, caption=section.title)
    plt = figures.pyplot_for(section)
    if plt is None:
        return section
    section.text(f"The curves: evaluation return against environment step, the mean over seeds; "
                 f"{curve_band_text(data)}.")
    curve_figure(plt, section, figures, exp, curves, "evaluation return (mean over seeds)", "evaluations")
    return section


def saturation_at(table, step):
    """The actor_saturation of the episode of episodes.csv that was running at `step` (the first to end at or
    after it), or None if the run ended before or that episode measured none."""
    for end, value in zip(table["end_step"], table["actor_saturation"]):
        if end >= step:
            return value if math.isfinite(value) else None
    return None


def saturation_table(report, data, figures):
    """Per env and agent: the mean over runs of the share of saturated actor outputs at each of `steps`, and the
    runs' final scores, seed by seed."""
    exp = data.exp
    steps = report["steps"]
    metric, primary, labels = primary_evaluation(report, data)
    section = Section(report.get("title") or "Actor saturation")
    section.text("Saturation: the share of the actor's outputs (every head and action dimension, before noise) with "
                 "|tanh| > 0.99 over the training episode running at that step, in percent, the mean over runs "
                 "(min–max in brackets). Score: each run's mean return over its evaluation episodes, seed by "
                 "seed.")
    header = ["Environment", "Agent"] + [f"saturated at {s:,} steps" for s in steps] + ["Score per seed", "Mean"]
    rows = []
    for env in exp["envs"]:
        for label in labels:
            row = [env, label]
            runs = data.runs(env, label)
            for step in steps:
                values = []
                for run in runs:
                    table = data.episodes(run, ["actor_saturation"])
                    value = saturation_at(table, step) if table is not None else None
                    if value is not None:
                        values.append(100.0 * value)
                if values:
                    row.append(f"{sum(values) / len(values):.1f} ({min(values):.1f}–{max(values):.1f})")
                else:
                    row.append(DASH)
            scores = []
            for seed in exp["seeds"]:
                seed_runs = data.runs(env, label, seed)
                values = data.eval_column(seed_runs[0], primary, metric) if seed_runs else None
                scores.append(format_value(mean_sigma(values)[0]) if values else DASH)
                if values:
                    scores[-1] = f"{seed}: {scores[-1]}"
            finals = [mean_sigma(v)[0] for v in (data.eval_column(r, primary, metric) for r in runs) if v]
            row.append(", ".join(scores))
            row.append(format_value(sum(finals) / len(finals)) if finals else DASH)
            rows.append(row)
    section.table(header, rows)
    return section


def sampler_table(report, data, figures):
    exp = data.exp
    primary = exp["samplers"][0]
    section = Section(report.get("title") or "Action samplers during evaluation")
    section.text(f"Mean {PM} 3\u03c3 of the evaluation return with each sampler, pooled over seeds, for the agents "
                 f"with M > 1; the last column is the mean relative Q deviation of Eq. 5.1 "
                 f"((max_m Q \u2212 min_m Q) / mean_m |Q|) over the primary evaluation's episodes "
                 f"(sampler `{primary}`), in percent.")
    rows = []
    for env in exp["envs"]:
        for agent in exp["agents"]:
            if agent["heads"] <= 1:
                continue
            row = [env, agent["label"], str(agent["heads"])]
            evaluated = run_samplers(data.runs(env, agent["label"]))
            for sampler in exp["samplers"]:
                if sampler not in evaluated:  # the agent's own samplers differ from another agent's
                    row.append(DASH)
                    continue
                values, used, expected = data.pooled(env, agent["label"], sampler, "return")
                row.append(format_pm(values) + seeds_note(used, expected))
            deviations, _, _ = data.pooled(env, agent["label"], primary, "q_deviation")
            row.append(format_percent(math.fsum(deviations) / len(deviations) if deviations else None))
            rows.append(row)
    if not rows:
        section.text("*(no agent with M > 1 in this experiment)*")
        return section
    section.table(["Environment", "Agent", "M"] + [f"`{s}`" for s in exp["samplers"]] + ["Eq. 5.1 Q deviation"], rows)
    return section


def pick_run(data, report, section):
    """The run a trace refers to: the agent and seed, on report["env"] or else preferably the pendulum."""
    label = report["agent"]
    seed = report.get("seed", data.exp["seeds"][0])
    candidates = data.runs(report.get("env"), label, seed, complete=False)
    if not report.get("env"):
        pendulum = [r for r in candidates if r["env"] == "pendulum"]
        candidates = pendulum or candidates
    if not candidates:
        section.text(f"*(no run of agent {label!r} with seed {seed} in this experiment)*")
        return None
    run = candidates[0]
    if len(candidates) > 1:
        section.text(f"*(agent {label!r} seed {seed} ran on several environments; showing {run['env']}; "
                     "set \"env\" in the report entry to choose)*")
    if run["status"] != "complete":
        section.text(f"*(run `{run['id']}` is {run['status']}: {run['reason']})*")
        return None
    return run


def trace(report, data, figures):
    section = Section(report.get("title") or f"Trace of one evaluation episode ({report['agent']})")
    run = pick_run(data, report, section)
    if run is None:
        return section
    path = os.path.join(run["dir"], "trace.csv")
    pendulum = run["env"] == "pendulum"
    table = data.table(path, ["episode", "step", "reward", "head_std"] + (["obs_0", "obs_1"] if pendulum else []))
    if table is None:
        data.note(run, "no trace.csv (evaluation.trace_episodes is 0?)")
        section.text(f"*(run `{run['id']}` has no trace.csv)*")
        return section
    if not table["episode"]:
        section.text(f"*({path} has no steps)*")
        return section
    first = table["episode"][0]
    rows = [i for i, e in enumerate(table["episode"]) if e == first]
    steps = [table["step"][i] for i in rows]
    head_std = [table["head_std"][i] for i in rows]
    if pendulum:
        # The thesis's Fig. 5.3 angle: hanging = 0 deg, upright = +-180 deg (obs has theta = 0 upright).
        second = [math.degrees(math.atan2(-table["obs_1"][i], -table["obs_0"][i])) for i in rows]
        second_label = "angle (deg; 0 hanging, \u00b1180 upright)"
    else:
        second = [table["reward"][i] for i in rows]
        second_label = "reward"
    known = finite(head_std)
    section.text(f"Run `{run['id']}`, episode {first:g} of trace.csv ({len(rows)} steps): "
                 f"head standard deviation mean {f'{mean_sigma(known)[0]:.3g}' if known else DASH}, "
                 f"max {f'{max(known):.3g}' if known else DASH}"
                 + (f"; final angle {second[-1]:.0f}\u00b0" if pendulum else "") + ".")
    plt = figures.pyplot_for(section)
    if plt is None:
        return section
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    top.plot(steps, second, color="tab:blue", linewidth=1.4)
    top.set_ylabel(second_label)
    if pendulum:
        top.set_ylim(-190, 190)
        top.set_yticks([-180, -90, 0, 90, 180])
        for level in (-180, 180):
            top.axhline(level, color="gray", linestyle="--", linewidth=0.8)
    bottom.plot(steps, head_std, color="tab:red", linewidth=1.4)
    bottom.set_ylabel("std of actions across heads")
    bottom.set_xlabel("step")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    top.set_title(f"{section.title}\n{run['env']}, {run['agent']}, seed {run['seed']}", fontsize="medium")
    figure.tight_layout()
    publish(section, figures, figure, "trace")
    return section


def spread_curve(report, data, figures):
    exp = data.exp
    label = report["agent"]
    section = Section(report.get("title") or f"Head spread during training ({label})")
    envs = [report["env"]] if report.get("env") else [e for e in exp["envs"] if data.runs(e, label, complete=False)]
    curves = {env: (agent_curve(data, env, label, "mean_head_std"), agent_curve(data, env, label, "return"))
              for env in envs}
    section.text("From episodes.csv: the mean standard deviation of the actions across the heads and the training "
                 f"return against environment step, binned and averaged over seeds; {curve_band_text(data)}.")
    rows = []
    for env in envs:
        spread, returns = curves[env]
        n = len(data.runs(env, label))
        expected = len(data.runs(env, label, complete=False))
        rows.append([env, f"{n} of {expected}",
                     f"{spread[1][0]:.3g}" if spread[1] else DASH, f"{spread[1][-1]:.3g}" if spread[1] else DASH,
                     format_value(returns[1][0]) if returns[1] else DASH,
                     format_value(returns[1][-1]) if returns[1] else DASH])
    section.table(["Environment", "Seeds", "Head std, first bin", "Head std, last bin",
                   "Return, first bin", "Return, last bin"], rows, caption=section.title)
    plt = figures.pyplot_for(section)
    if plt is None:
        return section
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), dpi=110, sharex=True)
    for index, env in enumerate(envs):
        color = f"C{index % 10}"
        (sx, smean, slow, shigh, sseeds), (rx, rmean, rlow, rhigh, rseeds) = curves[env]
        if sx:
            top.plot(sx, smean, color=color, linewidth=1.4, label=env)
            if max(sseeds) >= 2:
                top.fill_between(sx, slow, shigh, color=color, alpha=0.2, linewidth=0)
        if rx:
            bottom.plot(rx, rmean, color=color, linewidth=1.4, label=env)
            if max(rseeds) >= 2:
                bottom.fill_between(rx, rlow, rhigh, color=color, alpha=0.2, linewidth=0)
    top.set_ylabel("std of actions across heads")
    bottom.set_ylabel("training return")
    bottom.set_xlabel("environment step")
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    top.set_title(f"{section.title}")
    figure.tight_layout()
    publish(section, figures, figure, "spread")
    return section


def wall_clock(report, data, figures):
    section = Section(report.get("title") or "Wall-clock time of training")
    rows = []
    total_seconds, total_steps = 0.0, 0
    for run in data.exp["runs"]:
        row = [run["id"], run["env"], run["agent"], str(run["seed"])]
        if run["status"] != "complete":
            rows.append(row + [DASH] * 4)
            continue
        path = run["summary_path"]
        train = get(run["summary"], "train", "object", path, "train")
        steps = get(train, "steps", "int", path, "train.steps")
        episodes = get(train, "episodes", "int", path, "train.episodes", required=False)
        seconds = get(train, "seconds", "number", path, "train.seconds")
        total_seconds += seconds
        total_steps += steps
        rate = f"{steps / seconds:.0f}" if seconds > 0 else DASH
        rows.append(row + [str(steps), DASH if episodes is None else str(episodes), f"{seconds:.1f}", rate])
    rows.append(["total", "", "", "", str(total_steps), "", f"{total_seconds:.1f}",
                 f"{total_steps / total_seconds:.0f}" if total_seconds > 0 else DASH])
    section.table(["Run", "Env", "Agent", "Seed", "Steps", "Episodes", "Train seconds", "Steps/s"], rows)
    return section


BUILDERS = {"score_table": score_table, "box_plot": box_plot, "learning_curves": learning_curves,
            "evaluation_curves": evaluation_curves,
            "sampler_table": sampler_table, "trace": trace, "spread_curve": spread_curve, "wall_clock": wall_clock,
            "saturation_table": saturation_table, "episode_ends": episode_ends}


# ---------------------------------------------------------------------------------------------------------

def header(exp, data):
    complete = len(data.runs())
    lines = [f"# {exp['title']}", ""]
    if exp["description"]:
        lines += [exp["description"], ""]
    samplers = ", ".join(f"`{s}`" + (" (primary)" if i == 0 else "") for i, s in enumerate(exp["samplers"]))
    lines += [f"- Experiment: `{exp['name']}`, size `{exp['size']}`",
              f"- Training steps per run: {exp['steps']}",
              f"- Seeds: {', '.join(str(s) for s in exp['seeds'])}",
              f"- Environments: {', '.join(exp['envs'])}",
              f"- Agents: {', '.join(a['label'] for a in exp['agents'])}",
              f"- Evaluation: {exp['eval_episodes'] if exp['eval_episodes'] is not None else '?'} episodes per run; "
              f"samplers {samplers}",
              f"- Runs complete: {complete} of {len(exp['runs'])}",
              f"- Numbers: mean {PM} 3\u03c3 (population \u03c3) of per-episode values pooled over seeds; integers "
              f"when |mean| \u2265 100, else one decimal; {DASH} where there is no value"]
    if any(report["kind"] in ("score_table", "learning_curves") for report in exp["reports"]):
        if data.stats.module is not None:
            lines.append(f"- Statistics over runs: estimate [95 % CI], percentile bootstrap over runs "
                         f"({data.stats.resamples} resamples, seed {data.stats.seed}); (1 run) where there is no "
                         "interval")
        else:
            lines.append("- Statistics over runs: not computed (numpy is not available)")
    return lines + [""]


def missing_section(exp, data):
    lines = []
    for run in exp["runs"]:
        if run["status"] != "complete":
            lines.append(f"- `{run['id']}` ({run['env']}, {run['agent']}, seed {run['seed']}): "
                         f"{run['status']} \u2014 {run['reason']}")
    for run_id, text in data.problems:
        lines.append(f"- `{run_id}`: {text}")
    if not lines:
        return []
    return ["## Missing or incomplete runs", ""] + lines + [""]


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Write the tables and figures of an experiment directory (written by mapg-experiment): "
                    "reads DIR/experiment.json and the runs' files, writes DIR/report.md and DIR/figures/*.png, "
                    "prints the tables and the path of report.md.")
    parser.add_argument("directory", metavar="DIR", help="the experiment directory (mapg-experiment's --out)")
    parser.add_argument("--out", metavar="FILE",
                        help="where to write the report (default DIR/report.md); figures go to figures/ beside it")
    parser.add_argument("--no-figures", action="store_true", help="write the tables only (no matplotlib needed)")
    parser.add_argument("--check", action="store_true",
                        help="only check DIR/experiment.json (its reports included) and exit: mapg-experiment's check "
                             "before any run starts")
    stats = Statistics()
    resamples = stats.resamples if stats.module is not None else "rl_stats.BOOTSTRAP_RESAMPLES"
    seed = stats.seed if stats.module is not None else "rl_stats.BOOTSTRAP_SEED"
    parser.add_argument("--resamples", metavar="N", type=int,
                        help=f"bootstrap resamples of each confidence interval (default {resamples})")
    parser.add_argument("--bootstrap-seed", metavar="S", type=int,
                        help=f"the seed of the bootstrap's random numbers (default {seed})")
    args = parser.parse_args(argv)
    if args.resamples is not None:
        if args.resamples < 1:
            fail(f"--resamples must be >= 1 (got {args.resamples})")
        stats.resamples = args.resamples
    if args.bootstrap_seed is not None:
        if args.bootstrap_seed < 0:
            fail(f"--bootstrap-seed must be >= 0 (got {args.bootstrap_seed})")
        stats.seed = args.bootstrap_seed
    if not os.path.isdir(args.directory):
        fail(f"{args.directory} is not a directory")

    exp = load_experiment(args.directory)
    if args.check:
        return 0
    data = Data(exp, stats)
    output = args.out or os.path.join(args.directory, "report.md")
    figures = Figures(os.path.join(os.path.dirname(os.path.abspath(output)), "figures"), exp["name"],
                      not args.no_figures)

    lines = header(exp, data)
    printed = []
    for report in exp["reports"]:
        section = BUILDERS[report["kind"]](report, data, figures)
        lines += [f"## {section.title}", ""]
        for part in section.parts:
            lines += [part, ""]
        printed += section.tables
    if not exp["reports"]:
        lines += ["*(the experiment lists no reports)*", ""]
    lines += missing_section(exp, data)

    temporary = output + ".tmp"
    try:
        with open(temporary, "w", encoding="utf-8") as handle:
            handle.write("\n".join(lines).rstrip("\n") + "\n")
        os.replace(temporary, output)
    except OSError as error:
        fail(f"cannot write {output}: {error}")

    for caption, table in printed:
        print(f"{caption}\n\n{table}\n")
    print(output)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ReportError as error:
        print(f"{PROGRAM}: {error}", file=sys.stderr)
        sys.exit(1)
