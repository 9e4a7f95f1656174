#!/usr/bin/python3
"""Checks the statistics over runs of experiment_report.py on a synthetic experiment directory: the mean and IQM
table beside the thesis's numbers, the probability of improvement, the normalised scores, the learning curves'
intervals, the bootstrap options and the refusal of malformed report entries.

Usage: /usr/bin/python3 scripts/test_report_statistics.py (or python3 -m unittest test_report_statistics in
scripts/). Exits with status 77 (a skipped test for ctest) when numpy is not available.
"""

import contextlib
import importlib.util
import io
import json
import os
import shutil
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

if importlib.util.find_spec("numpy") is None and __name__ == "__main__":  # rl_stats needs numpy
    print("test_report_statistics: numpy is not available; skipped", file=sys.stderr)
    sys.exit(77)

import experiment_report
import rl_stats

ENVS = ["hopper", "swimmer"]
AGENTS = [{"label": "DDPG", "algo": "ddpg", "heads": 1},
          {"label": "M = 10", "algo": "mapg", "heads": 10},
          {"label": "TD3", "algo": "td3", "heads": 1}]
SEEDS = [1, 2, 3, 4]
# Each run's score (the mean of its evaluation episodes); None: the run never finished.
SCORES = {
    ("hopper", "DDPG"): [100.0, 200.0, 300.0, 1000.0],  # mean 400, IQM 250
    ("hopper", "M = 10"): [1100.0, 1200.0, 1300.0, 1400.0],  # above every DDPG run: P = 1
    ("hopper", "TD3"): [500.0, None, None, None],  # one run: no interval
    ("swimmer", "DDPG"): [30.0, 40.0, 50.0, 60.0],
    ("swimmer", "M = 10"): [30.0, 40.0, 50.0, 60.0],  # the same as DDPG: P = 1/2
    ("swimmer", "TD3"): [10.0, 20.0, 30.0, 40.0],
}
# The thesis's mean is inside hopper DDPG's interval, below hopper M = 10's and above swimmer TD3's; hopper TD3 has
# one run, so no interval to hold it.
THESIS = {"hopper": {"DDPG": [603, 76], "M = 10": [824, 94], "TD3": [700, 50]}, "swimmer": {"TD3": [45, 5]}}
NORMALIZATION = {"hopper": [0, 1000], "swimmer": [0, 100]}


def write_csv(path, header, rows):
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(",".join(header) + "\n")
        for row in rows:
            handle.write(",".join(repr(float(v)) for v in row) + "\n")


def build(directory, reports):
    runs = []
    for env in ENVS:
        for agent in AGENTS:
            label = agent["label"]
            for seed, score in zip(SEEDS, SCORES[(env, label)]):
                rid = f"{env}-{agent['algo']}-s{seed}"
                rel = f"runs/{rid}"
                runs.append({"id": rid, "env": env, "agent": label, "seed": seed, "dir": rel})
                run_dir = os.path.join(directory, rel)
                os.makedirs(run_dir)
                if score is None:
                    continue
                # Four episodes around the score, so the run's score is their mean.
                write_csv(os.path.join(run_dir, "eval.csv"), ["episode", "return", "length"],
                          [[e, score + offset, 100] for e, offset in enumerate((-3.0, -1.0, 1.0, 3.0))])
                # Training episodes of 10 steps whose return is the run's score: every bin of the curve holds it.
                write_csv(os.path.join(run_dir, "episodes.csv"), ["episode", "end_step", "return"],
                          [[e, 10 * (e + 1), score] for e in range(20)])
                summary = {"format": "mapg.train.summary", "version": 1, "status": "complete",
                           "evaluations": [{"sampler": "uniform", "file": "eval.csv"}]}
                with open(os.path.join(run_dir, "summary.json"), "w", encoding="utf-8") as handle:
                    json.dump(summary, handle)
    experiment = {"format": "mapg.experiment", "version": 2, "name": "stats-test", "size": "quick",
                  "title": "Statistics", "envs": ENVS, "agents": AGENTS, "seeds": SEEDS, "steps": 200,
                  "evaluation": {"episodes": 4, "samplers": ["uniform"]}, "runs": runs, "reports": reports}
    with open(os.path.join(directory, "experiment.json"), "w", encoding="utf-8") as handle:
        json.dump(experiment, handle, indent=1)


REPORTS = [
    {"kind": "score_table", "title": "Scores", "thesis": THESIS},
    {"kind": "score_table", "title": "Against TD3", "compare": ["TD3", "M = 10"], "normalization": NORMALIZATION},
    {"kind": "score_table", "title": "Two baselines",
     "comparisons": [{"baseline": "DDPG", "compare": ["M = 10"]}, {"baseline": "TD3", "compare": ["M = 10", "DDPG"]}]},
    {"kind": "learning_curves", "title": "Curves of the IQM", "statistic": "iqm"},
    {"kind": "learning_curves", "title": "Curves of the mean"},
]


def run_report(directory, *options):
    with contextlib.redirect_stdout(io.StringIO()):
        experiment_report.main([directory, "--no-figures", *options])
    with open(os.path.join(directory, "report.md"), encoding="utf-8") as handle:
        return handle.read()


def section(markdown, title):
    text = markdown.split(f"## {title}\n", 1)[1]
    return text.split("\n## ", 1)[0]


def table(markdown, *first_header_cells):
    """(header, rows) of the first Markdown table whose header starts with `first_header_cells`; rows maps a row's
    first cell, and its first two cells, to {header cell: cell}."""
    lines = markdown.splitlines()
    for start, line in enumerate(lines):
        if not line.startswith("|"):
            continue
        header = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if header[:len(first_header_cells)] == list(first_header_cells):
            rows = {}
            for row_line in lines[start + 2:]:
                if not row_line.startswith("|"):
                    break
                row = [c.strip() for c in row_line.strip().strip("|").split(" | ")]
                rows[tuple(row[:2])] = dict(zip(header, row))
                rows[row[0]] = rows[tuple(row[:2])]
            return header, rows
    raise AssertionError(f"no table starting with {first_header_cells}")


def ci(interval, digits):
    return f"{interval.estimate:.{digits}f} [{interval.low:.{digits}f}, {interval.high:.{digits}f}]"


class ReportStatistics(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="report-statistics-")
        cls.dir = os.path.join(cls.root, "experiment")
        os.makedirs(cls.dir)
        build(cls.dir, REPORTS)
        cls.report = run_report(cls.dir)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.root, ignore_errors=True)

    def scores(self, env, label):
        return [s for s in SCORES[(env, label)] if s is not None]

    def test_mean_and_iqm(self):
        header, rows = table(section(self.report, "Scores"), "Environment", "Agent", "Runs")
        self.assertEqual(header[2:], ["Runs", "Mean [95 % CI]", "IQM [95 % CI]", "Thesis mean \u00b1 3\u03c3",
                                      "Against the thesis's mean"])
        hopper = rows[("hopper", "DDPG")]
        self.assertEqual(hopper["Runs"], "4")
        self.assertEqual(hopper["Mean [95 % CI]"], ci(rl_stats.mean_ci(self.scores("hopper", "DDPG")), 0))
        self.assertEqual(hopper["IQM [95 % CI]"], ci(rl_stats.iqm_ci(self.scores("hopper", "DDPG")), 0))
        self.assertTrue(hopper["Mean [95 % CI]"].startswith("400 ["))
        self.assertTrue(hopper["IQM [95 % CI]"].startswith("250 ["))
        self.assertEqual(rows[("swimmer", "M = 10")]["Mean [95 % CI]"],
                         ci(rl_stats.mean_ci(self.scores("swimmer", "M = 10")), 1))

    def test_one_run(self):
        _, rows = table(section(self.report, "Scores"), "Environment", "Agent", "Runs")
        td3 = rows[("hopper", "TD3")]
        self.assertEqual(td3["Runs"], "1 of 4")
        self.assertEqual(td3["Mean [95 % CI]"], "500 (1 run)")
        self.assertEqual(td3["IQM [95 % CI]"], "500 (1 run)")

    def test_against_thesis(self):
        _, rows = table(section(self.report, "Scores"), "Environment", "Agent", "Runs")
        column = "Against the thesis's mean"
        hopper = rl_stats.mean_ci(self.scores("hopper", "DDPG"))
        self.assertLess(hopper.low, 603)
        self.assertGreater(hopper.high, 603)
        self.assertEqual(rows[("hopper", "DDPG")][column], "within the CI")
        self.assertGreater(rl_stats.mean_ci(self.scores("hopper", "M = 10")).low, 824)
        self.assertEqual(rows[("hopper", "M = 10")][column], "above")
        self.assertLess(rl_stats.mean_ci(self.scores("swimmer", "TD3")).high, 45)
        self.assertEqual(rows[("swimmer", "TD3")][column], "below")
        # One run has no interval, and a cell the thesis does not give has nothing to stand against.
        self.assertEqual(rows[("hopper", "TD3")][column], experiment_report.DASH)
        self.assertEqual(rows[("swimmer", "DDPG")][column], experiment_report.DASH)
        self.assertIn("Against the thesis's mean, of the 3 cells with an interval: 1 above (hopper M = 10); "
                      "1 below (swimmer TD3); 1 within the CI (hopper DDPG).", self.report)

    def test_thesis_beside(self):
        _, rows = table(section(self.report, "Scores"), "Environment", "Agent", "Runs")
        self.assertEqual(rows[("hopper", "DDPG")]["Thesis mean \u00b1 3\u03c3"], "603 \u00b1 76")
        self.assertEqual(rows[("hopper", "M = 10")]["Thesis mean \u00b1 3\u03c3"], "824 \u00b1 94")
        self.assertEqual(rows[("swimmer", "DDPG")]["Thesis mean \u00b1 3\u03c3"], experiment_report.DASH)
        # No thesis map: no thesis column.
        header, _ = table(section(self.report, "Against TD3"), "Environment", "Agent", "Runs")
        self.assertNotIn("Thesis mean \u00b1 3\u03c3", header)

    def test_probability_of_improvement(self):
        header, rows = table(section(self.report, "Scores"), "P(X > DDPG)")
        self.assertEqual(header, ["P(X > DDPG)", "hopper", "swimmer", "Mean over environments"])
        self.assertEqual(list(r for r in rows if isinstance(r, str)), ["M = 10"])  # the MAPG agents by default
        row = rows["M = 10"]
        self.assertEqual(row["hopper"], "1.00 [1.00, 1.00]")
        self.assertEqual(row["swimmer"], ci(rl_stats.probability_of_improvement_ci(
            [self.scores("swimmer", "M = 10")], [self.scores("swimmer", "DDPG")]), 2))
        self.assertTrue(row["swimmer"].startswith("0.50 ["))
        overall = rl_stats.probability_of_improvement_ci(
            [self.scores(env, "M = 10") for env in ENVS], [self.scores(env, "DDPG") for env in ENVS])
        self.assertEqual(row["Mean over environments"], ci(overall, 2))
        self.assertTrue(row["Mean over environments"].startswith("0.75 ["))

    def test_compared_agents_and_one_run(self):
        _, rows = table(section(self.report, "Against TD3"), "P(X > DDPG)")
        self.assertEqual(list(r for r in rows if isinstance(r, str)), ["TD3", "M = 10"])
        td3 = rows["TD3"]
        self.assertEqual(td3["hopper"], "0.75 (1 vs 4 runs)")  # 500 beats 3 of the 4 DDPG runs
        self.assertEqual(td3["swimmer"], ci(rl_stats.probability_of_improvement_ci(
            [self.scores("swimmer", "TD3")], [self.scores("swimmer", "DDPG")]), 2))
        mean = (0.75 + float(rl_stats.probability_of_improvement(self.scores("swimmer", "TD3"),
                                                                self.scores("swimmer", "DDPG")))) / 2
        self.assertEqual(td3["Mean over environments"], f"{mean:.2f} (no interval: 1 run on hopper)")

    def test_comparisons(self):
        text = section(self.report, "Two baselines")
        _, over_ddpg = table(text, "P(X > DDPG)")
        self.assertEqual(list(r for r in over_ddpg if isinstance(r, str)), ["M = 10"])
        self.assertEqual(over_ddpg["M = 10"]["hopper"], "1.00 [1.00, 1.00]")
        header, over_td3 = table(text, "P(X > TD3)")
        self.assertEqual(header, ["P(X > TD3)", "hopper", "swimmer", "Mean over environments"])
        self.assertEqual(list(r for r in over_td3 if isinstance(r, str)), ["M = 10", "DDPG"])
        self.assertEqual(over_td3["DDPG"]["hopper"], "0.25 (4 vs 1 run)")  # only 1000 beats TD3's 500
        self.assertEqual(over_td3["M = 10"]["swimmer"], ci(rl_stats.probability_of_improvement_ci(
            [self.scores("swimmer", "M = 10")], [self.scores("swimmer", "TD3")]), 2))

    def test_normalized(self):
        header, rows = table(section(self.report, "Against TD3"), "Agent", "Environments")
        self.assertEqual(header, ["Agent", "Environments", "Normalised mean [95 % CI]", "Normalised IQM [95 % CI]"])
        normalized = [[s / 1000 for s in self.scores("hopper", "M = 10")], [s / 100 for s in self.scores("swimmer",
                                                                                                         "M = 10")]]
        row = rows["M = 10"]
        self.assertEqual(row["Environments"], "2")
        self.assertEqual(row["Normalised mean [95 % CI]"], ci(rl_stats.pooled_ci(normalized, rl_stats.mean), 2))
        self.assertTrue(row["Normalised mean [95 % CI]"].startswith("0.85 ["))
        self.assertEqual(row["Normalised IQM [95 % CI]"], ci(rl_stats.pooled_ci(normalized, rl_stats.iqm), 2))
        self.assertTrue(rows["TD3"]["Normalised mean [95 % CI]"].endswith("(no interval: 1 run on hopper)"))
        self.assertNotIn("Normalised", section(self.report, "Scores"))  # only with "normalization"

    def test_learning_curves(self):
        iqm_curves, mean_curves = section(self.report, "Curves of the IQM"), section(self.report, "Curves of the mean")
        _, rows = table(iqm_curves, "Environment", "DDPG")
        self.assertEqual(rows["hopper"]["DDPG"], "250")  # the IQM of the seeds' returns
        _, rows = table(mean_curves, "Environment", "DDPG")
        self.assertEqual(rows["hopper"]["DDPG"], "400")
        column = "Return, last bin, IQM [95 % CI]"
        header, rows = table(iqm_curves, "Environment", "Agent", "Seeds in the last bin")
        self.assertEqual(header[3], column)
        self.assertEqual(rows[("hopper", "DDPG")][column], ci(rl_stats.iqm_ci(self.scores("hopper", "DDPG")), 0))
        self.assertEqual(rows[("hopper", "TD3")][column], "500 (1 run)")
        self.assertEqual(rows[("hopper", "TD3")]["Seeds in the last bin"], "1")
        self.assertIn("95 % percentile bootstrap interval of the IQM", iqm_curves)

    def test_header_and_reproducible(self):
        self.assertIn("percentile bootstrap over runs (2000 resamples, seed 0)", self.report)
        self.assertEqual(run_report(self.dir), self.report)
        other = run_report(self.dir, "--resamples", "300", "--bootstrap-seed", "5")
        self.assertIn("(300 resamples, seed 5)", other)
        _, rows = table(section(other, "Scores"), "Environment", "Agent", "Runs")
        self.assertEqual(rows[("hopper", "DDPG")]["Mean [95 % CI]"],
                         ci(rl_stats.mean_ci(self.scores("hopper", "DDPG"), resamples=300, seed=5), 0))

    def test_bad_entries(self):
        bad_entries = [
            ({"kind": "score_table", "baseline": "PPO"}, "reports[0].baseline"),
            ({"kind": "score_table", "compare": ["M = 10", "SAC"]}, "reports[0].compare"),
            ({"kind": "score_table", "comparisons": [{"baseline": "DDPG", "compare": ["SAC"]}]},
             "reports[0].comparisons[0].compare"),
            ({"kind": "score_table", "comparisons": [{"compare": ["M = 10"]}]}, "reports[0].comparisons[0].baseline"),
            ({"kind": "score_table", "comparisons": [{"baseline": "DDPG", "compare": ["DDPG"]}]},
             "reports[0].comparisons[0].compare"),
            ({"kind": "score_table", "baseline": "DDPG", "comparisons": [{"baseline": "DDPG", "compare": ["M = 10"]}]},
             "reports[0].comparisons"),
            ({"kind": "score_table", "comparisons": []}, "reports[0].comparisons"),
            ({"kind": "score_table", "normalization": {"hopper": [1, 1]}}, "reports[0].normalization.hopper"),
            ({"kind": "learning_curves", "statistic": "median"}, "reports[0].statistic"),
        ]
        for n, (entry, field) in enumerate(bad_entries):
            directory = os.path.join(self.root, f"bad-{n}")
            os.makedirs(directory)
            build(directory, [entry])
            with self.assertRaises(experiment_report.ReportError) as raised:
                experiment_report.main([directory, "--no-figures"])
            self.assertIn(f'"{field}"', str(raised.exception))
        with self.assertRaises(experiment_report.ReportError):
            experiment_report.main([self.dir, "--resamples", "0"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
