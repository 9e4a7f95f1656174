#!/usr/bin/python3
"""Checks scripts/experiment_report.py on a synthetic experiment directory.

Usage: /usr/bin/python3 tests/examples/test_experiment_report.py SCRIPT [WORK_DIR]

Builds an experiment of 2 envs x 3 agents x 2 seeds with known evaluation returns, episodes.csv files
and a pendulum trace.csv, one run left without its files, runs the report script on it and compares the
tables with numbers computed here from the values written. Also checks the error exit on a malformed
experiment.json and on a run file missing a column, and the tables-only modes.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None
WORK = None
DASH = "\u2014"

ENVS = ["pendulum", "hopper"]
AGENTS = [{"label": "DDPG", "algo": "ddpg", "heads": 1, "noise": "default"},
          {"label": "M = 5", "algo": "mapg", "heads": 5, "noise": "default"},
          {"label": "M = 10, no noise", "algo": "mapg", "heads": 10, "noise": "none"}]
SEEDS = [1, 2]
SAMPLERS = ["uniform", "greedy", "fixed:0"]
EPISODES = 6
MISSING = "hopper-m5-s2"
SHORT = {"DDPG": "ddpg", "M = 5": "m5", "M = 10, no noise": "m10"}
THESIS = {"hopper": {"DDPG": [603, 76], "M = 5": [619, 157], "M = 10, no noise": None}}


def run_id(env, label, seed):
    return f"{env}-{SHORT[label]}-s{seed}"


def eval_returns(env, agent_index, seed, sampler_index):
    """Known per-episode returns; pendulum M = 10 stays below 100 in magnitude (one-decimal rounding)."""
    base = {"pendulum": [-180.0, -130.0, -55.0], "hopper": [300.0, 450.0, 700.0]}[env][agent_index]
    values = [base + 7.3 * seed + 11.9 * ((e * (seed + 2) + 3 * sampler_index) % 5) - 0.37 * e
              for e in range(EPISODES)]
    return values


def train_return(episode, seed, agent_index):
    return -500.0 + 10.0 * episode + 15.0 * seed * math.sin(episode) + 50.0 * agent_index


def eval_curve(env, agent_index, seed):
    """Known evaluations during training (eval_curve.csv) of a hopper run: (steps, means), the best one second."""
    base = eval_returns(env, agent_index, seed, 0)[0]
    return [250, 500, 750, 1000], [base + 10.0 * seed, base + 60.0 + seed, base + 40.0, base + 30.0]


NO_CURVE = "hopper-m10-s2"  # trained without evaluation.every: its cell counts one run of two


def write_csv(path, header, rows):
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(",".join(header) + "\n")
        for row in rows:
            handle.write(",".join("nan" if isinstance(v, float) and math.isnan(v) else repr(v) if isinstance(v, float)
                                  else str(v) for v in row) + "\n")


def build(directory):
    """Writes the synthetic experiment; returns {(env, label, seed, sampler): [returns]} and the
    q deviations {(env, label, seed): [values]} as written (nan included)."""
    returns, deviations = {}, {}
    runs = []
    for env in ENVS:
        for a, agent in enumerate(AGENTS):
            label = agent["label"]
            for seed in SEEDS:
                rid = run_id(env, label, seed)
                rel = f"runs/{rid}"
                runs.append({"id": rid, "env": env, "agent": label, "seed": seed, "dir": rel})
                run_dir = os.path.join(directory, rel)
                os.makedirs(run_dir)
                if rid == MISSING:
                    continue  # started, never finished: no files at all
                evaluations = []
                for s, sampler in enumerate(SAMPLERS):
                    values = eval_returns(env, a, seed, s)
                    if (env, label, seed, sampler) == ("hopper", "M = 10, no noise", 2, "uniform"):
                        values[3] = float("nan")  # an unmeasured episode must be left out
                    returns[(env, label, seed, sampler)] = values
                    heads = agent["heads"]
                    q_dev = [float("nan")] * EPISODES if heads == 1 else \
                        [0.001 * heads + 0.0003 * e + 0.0001 * seed for e in range(EPISODES)]
                    head_std = [float("nan")] * EPISODES if heads == 1 else [0.1 + 0.01 * e for e in range(EPISODES)]
                    if s == 0:
                        deviations[(env, label, seed)] = q_dev
                    name = "eval.csv" if s == 0 else "eval-" + sampler.replace(":", "-") + ".csv"
                    write_csv(os.path.join(run_dir, name), ["episode", "return", "length", "head_std", "q_deviation",
                                                           "distance", "laps", "braking_share"],
                              [[e, values[e], 200, head_std[e], q_dev[e], float("nan"), e % 2, 0.1 * s + 0.01 * seed]
                               for e in range(EPISODES)])
                    finite = [v for v in values if not math.isnan(v)]
                    evaluations.append({"sampler": sampler, "file": name, "episodes": EPISODES,
                                        "mean": sum(finite) / len(finite), "stddev": 0.0, "min": min(finite),
                                        "max": max(finite), "mean_head_std": None, "mean_q_deviation": None,
                                        "mean_distance": None,
                                        "end_reasons": {"off_track": seed, "time_limit": EPISODES - seed}})
                if env == "hopper" and rid != NO_CURVE:
                    steps, means = eval_curve(env, a, seed)
                    write_csv(os.path.join(run_dir, "eval_curve.csv"), ["step", "episodes", "mean", "stddev", "min",
                                                                       "max"],
                              [[step, 10, mean, 1.5, mean - 2.0, mean + 2.0] for step, mean in zip(steps, means)])
                header = ["episode", "end_step", "length", "return", "terminated", "truncated", "seconds",
                          "elapsed_seconds", "updates", "mean_critic_loss", "mean_q", "mean_head_std",
                          "mean_q_deviation", "actor_saturation"]
                rows = []
                for e in range(40):
                    spread = float("nan") if agent["heads"] == 1 else 0.5 / (1 + e) + 0.01 * seed
                    rows.append([e, 25 * (e + 1), 25, train_return(e, seed, a), 0, 1, 0.01, 0.01 * e,
                                 25 * e, 0.5, -3.0, spread, float("nan"), 0.01 * e + 0.1 * seed])
                write_csv(os.path.join(run_dir, "episodes.csv"), header, rows)
                if env == "pendulum" and label == "M = 10, no noise" and seed == 1:
                    trace_rows = []
                    for episode in (0, 1):
                        for step in range(50):
                            theta = math.pi * (1 - step / 49.0) + 0.1 * (step == 49)
                            trace_rows.append([episode, step, step % 10, -1.0, 0.2 * math.exp(-step / 10.0), 0.001,
                                               math.cos(theta), math.sin(theta), 0.5, 0.3])
                    write_csv(os.path.join(run_dir, "trace.csv"),
                              ["episode", "step", "head", "reward", "head_std", "q_deviation", "obs_0", "obs_1",
                               "obs_2", "action_0"], trace_rows)
                summary = {"format": "mapg.train.summary", "version": 1, "status": "complete", "env": env,
                           "algo": agent["algo"], "heads": agent["heads"], "seed": seed, "noise": agent["noise"],
                           "train": {"steps": 1000, "episodes": 40, "updates": 900, "seconds": 2.5 * (a + 1)},
                           "evaluations": evaluations}
                with open(os.path.join(run_dir, "summary.json"), "w", encoding="utf-8") as handle:
                    json.dump(summary, handle)
    experiment = {
        "format": "mapg.experiment", "version": 2, "name": "table-test", "size": "quick",
        "title": "Synthetic experiment", "description": "Two environments, three agents, two seeds.",
        "envs": ENVS, "agents": AGENTS, "seeds": SEEDS, "steps": 1000,
        "evaluation": {"episodes": EPISODES, "samplers": SAMPLERS, "trace_episodes": 1},
        "reports": [
            {"kind": "score_table", "metric": "return", "thesis": THESIS, "thesis_env_names": {"hopper": "Hopper-v1"}},
            {"kind": "box_plot", "metric": "return"},
            {"kind": "score_table", "metric": "distance", "title": "Distance raced"},
            {"kind": "learning_curves"},
            {"kind": "evaluation_curves"},
            {"kind": "sampler_table"},
            {"kind": "trace", "agent": "M = 10, no noise", "seed": 1},
            {"kind": "spread_curve", "agent": "M = 10, no noise"},
            {"kind": "wall_clock"},
            {"kind": "saturation_table", "steps": [100, 990]},
            {"kind": "episode_ends"}],
        "runs": runs}
    with open(os.path.join(directory, "experiment.json"), "w", encoding="utf-8") as handle:
        json.dump(experiment, handle, indent=1)
    return returns, deviations


def pm(values):
    """mean ± 3σ, computed here: population σ, integers when |mean| >= 100, else one decimal."""
    values = [v for v in values if not math.isnan(v)]
    n = len(values)
    mean = sum(values) / n
    sigma = math.sqrt(sum((v - mean) ** 2 for v in values) / n)
    digits = 0 if abs(mean) >= 100 else 1
    return f"{mean:.{digits}f} \u00b1 {3 * sigma:.{digits}f}"


def tables(markdown):
    """Every Markdown table of the text as a list of rows (lists of cells), header first."""
    found, current = [], []
    for line in markdown.splitlines() + [""]:
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
            if not all(set(c) <= {"-"} for c in line.strip().strip("|").split("|")):
                current.append(cells)
        elif current:
            found.append(current)
            current = []
    return found


def find_table(markdown, first_header_cells, after=None):
    if after is not None:
        if after not in markdown:
            raise AssertionError(f"no {after!r} in report.md")
        markdown = markdown.split(after, 1)[1]
    for table in tables(markdown):
        if table[0][:len(first_header_cells)] == first_header_cells:
            return table
    raise AssertionError(f"no table with header starting {first_header_cells} in report.md")


def cell(table, row_key, column):
    header = table[0]
    column_index = header.index(column)
    key_width = len(row_key)
    for row in table[1:]:
        if row[:key_width] == row_key:
            return row[column_index]
    raise AssertionError(f"no row {row_key} in table with header {header}")


def run_script(*args, python_flags=()):
    return subprocess.run([sys.executable, *python_flags, SCRIPT, *args], capture_output=True, text=True,
                          timeout=300)


def has_matplotlib(python_flags=()):
    return subprocess.run([sys.executable, *python_flags, "-c", "import matplotlib"],
                          capture_output=True).returncode == 0


class ExperimentReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="experiment-report-", dir=WORK)
        cls.dir = os.path.join(cls.root, "experiment")
        os.makedirs(cls.dir)
        cls.returns, cls.deviations = build(cls.dir)
        cls.result = run_script(cls.dir)
        path = os.path.join(cls.dir, "report.md")
        cls.report = ""
        if os.path.exists(path):
            with open(path, encoding="utf-8") as handle:
                cls.report = handle.read()

    @classmethod
    def tearDownClass(cls):
        if not os.environ.get("KEEP"):
            shutil.rmtree(cls.root, ignore_errors=True)

    def pooled(self, env, label, sampler="uniform"):
        values = []
        for seed in SEEDS:
            values += self.returns.get((env, label, seed, sampler), [])
        return values

    def test_exit_and_output(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        self.assertTrue(self.report, "report.md was not written")
        self.assertEqual(self.result.stdout.strip().splitlines()[-1], os.path.join(self.dir, "report.md"))
        self.assertIn("| Environment | DDPG | M = 5 | M = 10, no noise |", self.result.stdout)
        self.assertTrue(self.report.startswith("# Synthetic experiment"))
        self.assertIn("Two environments, three agents, two seeds.", self.report)

    def test_score_table_cells(self):
        table = find_table(self.report, ["Environment", "DDPG"])
        for env in ENVS:
            for agent in AGENTS:
                label = agent["label"]
                expected = pm(self.pooled(env, label))
                if run_id(env, label, 2) == MISSING:
                    expected += " (1 of 2 seeds)"
                self.assertEqual(cell(table, [env], label), expected, f"{env}, {label}")
        # The cell with a nan episode, pooled over both seeds, and a cell below 100 in magnitude.
        self.assertEqual(cell(table, ["hopper"], "M = 10, no noise"), pm(self.pooled("hopper", "M = 10, no noise")))
        self.assertRegex(cell(table, ["pendulum"], "M = 10, no noise"), r"^-\d+\.\d \u00b1 \d+\.\d$")

    def test_thesis_rows(self):
        table = find_table(self.report, ["Environment", "DDPG"])
        self.assertEqual(cell(table, ["Hopper-v1 (thesis)"], "DDPG"), "603 \u00b1 76")
        self.assertEqual(cell(table, ["Hopper-v1 (thesis)"], "M = 5"), "619 \u00b1 157")
        self.assertEqual(cell(table, ["Hopper-v1 (thesis)"], "M = 10, no noise"), DASH)
        self.assertEqual(cell(table, ["pendulum (thesis)"], "DDPG"), DASH)
        rows = [row[0] for row in table[1:]]
        self.assertEqual(rows.index("Hopper-v1 (thesis)"), rows.index("hopper") + 1)

    def test_distance_not_measured(self):
        # The distance column is nan off TORCS: every cell is a dash, and no thesis rows were asked for.
        table = find_table(self.report, ["Environment", "DDPG"], after="## Distance raced")
        self.assertEqual([row[0] for row in table[1:]], ENVS)
        for row in table[1:]:
            self.assertEqual(row[1:], [DASH] * len(AGENTS), row)

    def test_per_seed_table(self):
        table = find_table(self.report, ["Environment", "Agent", "seed 1"])
        values = self.returns[("hopper", "DDPG", 2, "uniform")]
        self.assertEqual(cell(table, ["hopper", "DDPG"], "seed 2"), f"{sum(values) / len(values):.0f}")
        self.assertEqual(cell(table, ["hopper", "M = 5"], "seed 2"), DASH)

    def test_missing_run_listed(self):
        self.assertIn("## Missing or incomplete runs", self.report)
        missing = self.report.split("## Missing or incomplete runs", 1)[1]
        self.assertIn(MISSING, missing)
        self.assertNotIn("hopper-m5-s1", missing)

    def test_learning_curve_last_bin(self):
        # 40 episodes of 25 steps: 40 bins of one episode each, the last holding episode 39 only.
        table = find_table(self.report, ["Environment", "DDPG"], after="## Learning curves")
        for a, agent in enumerate(AGENTS):
            seeds = [s for s in SEEDS if run_id("hopper", agent["label"], s) != MISSING]
            mean = sum(train_return(39, s, a) for s in seeds) / len(seeds)
            self.assertEqual(cell(table, ["hopper"], agent["label"]), f"{mean:.{0 if abs(mean) >= 100 else 1}f}")

    def test_evaluation_curves(self):
        # Each hopper run's best evaluation is its second, base + 60 + seed; its final evaluation the mean of eval.csv.
        table = find_table(self.report, ["Environment", "Agent", "Runs", "Best evaluation during training, mean ± σ"])
        best_column, final_column = table[0][3], table[0][4]

        def over_runs(values):
            mean = sum(values) / len(values)
            sigma = math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))
            return f"{mean:.0f} ± {sigma:.0f}" if len(values) > 1 else f"{mean:.0f} (1 run)"

        best = [eval_curve("hopper", 0, seed)[1][1] for seed in SEEDS]
        finals = [sum(self.returns[("hopper", "DDPG", seed, "uniform")]) / EPISODES for seed in SEEDS]
        self.assertEqual(cell(table, ["hopper", "DDPG"], "Runs"), "2 of 2")
        self.assertEqual(cell(table, ["hopper", "DDPG"], best_column), over_runs(best))
        self.assertEqual(cell(table, ["hopper", "DDPG"], final_column), over_runs(finals))
        # M = 5's seed 2 never finished; M = 10's seed 2 has no eval_curve.csv: one run each.
        self.assertEqual(cell(table, ["hopper", "M = 5"], "Runs"), "1 of 2")
        self.assertEqual(cell(table, ["hopper", "M = 5"], best_column), over_runs([eval_curve("hopper", 1, 1)[1][1]]))
        self.assertEqual(cell(table, ["hopper", "M = 10, no noise"], "Runs"), "1 of 2")
        self.assertIn(f"`{NO_CURVE}`: no evaluations during training", self.report)
        self.assertEqual(cell(table, ["pendulum", "DDPG"], "Runs"), "0 of 2")
        self.assertEqual(cell(table, ["pendulum", "DDPG"], best_column), DASH)

    def test_saturation_table(self):
        # Episode e ends at step 25 (e + 1) with saturation 0.01 e + 0.1 seed: step 100 is in episode 3, 990 in 39.
        table = find_table(self.report, ["Environment", "Agent", "saturated at 100 steps"])
        self.assertEqual(cell(table, ["hopper", "DDPG"], "saturated at 100 steps"), "18.0 (13.0\u201323.0)")
        self.assertEqual(cell(table, ["hopper", "DDPG"], "saturated at 990 steps"), "54.0 (49.0\u201359.0)")
        seeds = [s for s in SEEDS if run_id("hopper", "M = 5", s) != MISSING]
        self.assertEqual(len(seeds), 1)
        self.assertEqual(cell(table, ["hopper", "M = 5"], "saturated at 100 steps"),
                         f"{3 + 10 * seeds[0]:.1f} ({3 + 10 * seeds[0]:.1f}\u2013{3 + 10 * seeds[0]:.1f})")

    def test_episode_ends(self):
        # Each run ended `seed` of its 6 episodes off the track, the rest at the time limit; laps alternate 0, 1;
        # the braking share is 0.1 × the sampler's index + 0.01 × the seed.
        table = find_table(self.report, ["Environment", "Agent", "Sampler", "Episodes"])
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`greedy`"], "Episodes"), str(2 * EPISODES))
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`greedy`"], "off_track"), f"{100 * 3 / 12:.2f} %")
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`greedy`"], "time_limit"), f"{100 * 9 / 12:.2f} %")
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`greedy`"], "stuck"), "0.00 %")
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`fixed:0`"], "Braking"), f"{100 * 0.215:.2f} %")
        self.assertEqual(cell(table, ["pendulum", "M = 5", "`fixed:0`"], "Laps"), "0.5")
        self.assertEqual(cell(table, ["hopper", "M = 5", "`uniform`"], "Episodes"), str(EPISODES))  # one seed missing

    def test_sampler_table(self):
        table = find_table(self.report, ["Environment", "Agent", "M"])
        keys = [tuple(row[:2]) for row in table[1:]]
        self.assertNotIn(("pendulum", "DDPG"), keys)  # M = 1 has no heads to sample from
        for sampler in SAMPLERS:
            self.assertEqual(cell(table, ["pendulum", "M = 5"], f"`{sampler}`"),
                             pm(self.pooled("pendulum", "M = 5", sampler)))
        deviations = self.deviations[("pendulum", "M = 10, no noise", 1)] + \
            self.deviations[("pendulum", "M = 10, no noise", 2)]
        percent = 100 * sum(deviations) / len(deviations)
        self.assertEqual(cell(table, ["pendulum", "M = 10, no noise"], "Eq. 5.1 Q deviation"), f"{percent:.2f} %")
        self.assertEqual(cell(table, ["hopper", "M = 5"], "`uniform`"),
                         pm(self.pooled("hopper", "M = 5")) + " (1 of 2 seeds)")

    def test_trace_angle_convention(self):
        theta = 0.1  # the last step of episode 0: just past upright
        angle = math.degrees(math.atan2(-math.sin(theta), -math.cos(theta)))
        self.assertIn(f"final angle {angle:.0f}\u00b0", self.report)
        self.assertIn("(50 steps)", self.report)  # only the first of the two traced episodes

    def test_wall_clock(self):
        table = find_table(self.report, ["Run", "Env"])
        self.assertEqual(cell(table, ["hopper-ddpg-s1"], "Steps/s"), f"{1000 / 2.5:.0f}")
        self.assertEqual(cell(table, [MISSING], "Train seconds"), DASH)

    def test_figures(self):
        if not has_matplotlib():
            self.skipTest("matplotlib is not available to " + sys.executable)
        for suffix in ("box", "curves", "evaluations", "trace", "spread"):
            path = os.path.join(self.dir, "figures", f"table-test-{suffix}.png")
            self.assertTrue(os.path.isfile(path), path)
            self.assertGreater(os.path.getsize(path), 1000, path)
            self.assertIn(f"](figures/table-test-{suffix}.png)", self.report)

    def copy(self, name):
        target = os.path.join(self.root, name)
        shutil.copytree(self.dir, target)
        shutil.rmtree(os.path.join(target, "figures"), ignore_errors=True)
        os.remove(os.path.join(target, "report.md"))
        return target

    def test_malformed_experiment(self):
        target = self.copy("malformed")
        path = os.path.join(target, "experiment.json")
        with open(path, encoding="utf-8") as handle:
            experiment = json.load(handle)
        experiment["agents"] = 5
        with open(path, "w", encoding="utf-8") as handle:
            json.dump(experiment, handle)
        result = run_script(target)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        message = result.stderr.strip()
        self.assertEqual(len(message.splitlines()), 1, message)
        self.assertIn("experiment.json", message)
        self.assertIn('"agents"', message)
        self.assertFalse(os.path.exists(os.path.join(target, "report.md")))

    def test_missing_column(self):
        target = self.copy("column")
        path = os.path.join(target, "runs", "pendulum-m5-s1", "eval.csv")
        with open(path, encoding="utf-8") as handle:
            lines = handle.read().splitlines()
        with open(path, "w", encoding="utf-8") as handle:
            handle.write("\n".join(line.split(",", 2)[0] + "," + line.split(",", 2)[2] for line in lines) + "\n")
        result = run_script(target)
        self.assertEqual(result.returncode, 1, result.stdout + result.stderr)
        message = result.stderr.strip()
        self.assertEqual(len(message.splitlines()), 1, message)
        self.assertIn(os.path.join("pendulum-m5-s1", "eval.csv"), message)
        self.assertIn("return", message)

    def test_no_figures(self):
        target = self.copy("tables-only")
        out = os.path.join(target, "elsewhere", "summary.md")
        os.makedirs(os.path.dirname(out))
        result = run_script(target, "--no-figures", "--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stdout.strip().splitlines()[-1], out)
        self.assertFalse(os.path.exists(os.path.join(target, "figures")))
        self.assertFalse(os.path.exists(os.path.join(target, "elsewhere", "figures")))
        with open(out, encoding="utf-8") as handle:
            text = handle.read()
        self.assertIn(pm(self.pooled("hopper", "DDPG")), text)
        self.assertNotIn("](figures/", text)

    def test_without_matplotlib(self):
        # -S leaves out the site directories, where Debian's matplotlib lives.
        if has_matplotlib(("-S",)):
            self.skipTest("matplotlib is importable even with python -S")
        target = self.copy("no-matplotlib")
        result = run_script(target, python_flags=("-S",))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(result.stderr.count("matplotlib is not available"), 1, result.stderr)
        with open(os.path.join(target, "report.md"), encoding="utf-8") as handle:
            self.assertIn(pm(self.pooled("hopper", "DDPG")), handle.read())


if __name__ == "__main__":
    if len(sys.argv) < 2:
        print("usage: test_experiment_report.py SCRIPT [WORK_DIR]", file=sys.stderr)
        sys.exit(2)
    SCRIPT = os.path.abspath(sys.argv[1])
    if len(sys.argv) > 2:
        WORK = os.path.abspath(sys.argv[2])
        os.makedirs(WORK, exist_ok=True)
    if not os.path.isfile(SCRIPT):
        print(f"test_experiment_report: {SCRIPT} does not exist", file=sys.stderr)
        sys.exit(2)
    program = unittest.main(argv=[sys.argv[0], "-v"], exit=False)
    sys.exit(0 if program.result.wasSuccessful() else 1)
