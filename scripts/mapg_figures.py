"""What mapg's plotting scripts (plot_learning_curve.py, experiment_report.py) share about writing a figure.

Imported from the scripts' own directory (Python puts a script's directory first on its path).
"""

import os


def save_figure(figure, output):
    """Writes the matplotlib `figure` to `output` (a .png path) through a temporary file renamed into place, so a
    crash never leaves a half-written image where a good one was. An OSError is the caller's to report."""
    temporary = output + ".tmp.png"
    figure.savefig(temporary)
    os.replace(temporary, output)
