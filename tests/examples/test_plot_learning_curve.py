#!/usr/bin/python3
"""Checks scripts/plot_learning_curve.py on a synthetic run directory.

Usage: /usr/bin/python3 tests/examples/test_plot_learning_curve.py SCRIPT [WORK_DIR]

The title comes from config.json's env, agent and seed (and preset); the picture is written with and without
eval_curve.csv (train's evaluations while training); a malformed eval_curve.csv ends the script with a message
naming the file, and no picture.
"""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

SCRIPT = None
WORK = None


def write(path, text):
    with open(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def make_run(directory, curve=None):
    shutil.rmtree(directory, ignore_errors=True)
    os.makedirs(directory)
    rows = "".join(f"{i},{(i + 1) * 200},200,{-1200.0 + 10 * i}\n" for i in range(20))
    write(os.path.join(directory, "episodes.csv"), "episode,end_step,length,return\n" + rows)
    write(os.path.join(directory, "eval.csv"), "episode,return\n0,-300.0\n1,-340.0\n")
    write(os.path.join(directory, "config.json"), json.dumps({
        "env": {"name": "pendulum", "max_episode_steps": 200},
        "agent": {"name": "mapg", "heads": 5}, "seed": 3, "preset": "baselines2018"}))
    if curve is not None:
        write(os.path.join(directory, "eval_curve.csv"), curve)


class PlotLearningCurve(unittest.TestCase):
    def run_script(self, directory):
        return subprocess.run([sys.executable, SCRIPT, directory], capture_output=True, text=True, check=False)

    def test_title_from_the_config(self):
        sys.path.insert(0, os.path.dirname(SCRIPT))  # beside it: mapg_figures
        spec = importlib.util.spec_from_file_location("plot_learning_curve", SCRIPT)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        directory = os.path.join(WORK, "title")
        make_run(directory)
        self.assertEqual(module.title_from(directory), "pendulum, MAPG, M = 5, seed 3, preset baselines2018")

    def test_with_and_without_the_curve(self):
        for name, curve in [("plain", None),
                            ("curve", "step,episodes,mean,stddev,min,max\n1000,2,-900.5,1,-901,-899\n"
                                      "2000,2,-400.0,1,-401,-399\n")]:
            directory = os.path.join(WORK, name)
            make_run(directory, curve)
            result = self.run_script(directory)
            self.assertEqual(result.returncode, 0, result.stderr)
            picture = os.path.join(directory, "learning_curve.png")
            with open(picture, "rb") as handle:
                self.assertEqual(handle.read(8), b"\x89PNG\r\n\x1a\n")

    def test_a_malformed_curve_is_refused(self):
        directory = os.path.join(WORK, "bad")
        make_run(directory, "step,episodes,mean\n1000,2,not-a-number\n")
        result = self.run_script(directory)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("eval_curve.csv", result.stderr)
        self.assertFalse(os.path.exists(os.path.join(directory, "learning_curve.png")))


if __name__ == "__main__":
    SCRIPT = os.path.abspath(sys.argv[1])
    WORK = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp()
    os.makedirs(WORK, exist_ok=True)
    unittest.main(argv=sys.argv[:1])
