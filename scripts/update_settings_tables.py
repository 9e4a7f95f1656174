#!/usr/bin/python3
"""Rewrites the settings tables of docs/torcs.md and docs/mujoco.md from the programs' --list-settings output.

The tables are made from the settings' descriptions in the code; the ctest entries *_settings_table fail when a
doc's table differs from what the program prints. After changing a description, run

    python3 scripts/update_settings_tables.py BUILD_DIR

It replaces, in order, the tables of each doc's "## Settings" section by the tables the programs print.
"""
import pathlib
import re
import subprocess
import sys


def tables_of(text):
    """The Markdown tables (runs of lines starting with '|') in text, each as one string."""
    return [m.group(0) for m in re.finditer(r"(?:^\|.*\n)+", text, flags=re.M)]


def printed_tables(command):
    return tables_of(subprocess.run(command, check=True, capture_output=True, text=True).stdout)


def rewrite(doc, tables):
    text = doc.read_text()
    start = text.index("\n## Settings\n")
    end = text.find("\n## ", start + 1)
    end = len(text) if end == -1 else end
    section = text[start:end]
    old = tables_of(section)
    if len(old) != len(tables):
        sys.exit(f"{doc}: the Settings section has {len(old)} tables, the programs print {len(tables)}")
    replacements = iter(tables)
    section = re.sub(r"(?:^\|.*\n)+", lambda _: next(replacements), section, flags=re.M)
    doc.write_text(text[:start] + section + text[end:])
    print(f"{doc}: {len(tables)} tables written")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    build = pathlib.Path(sys.argv[1])
    root = pathlib.Path(__file__).resolve().parent.parent
    torcs = build / "examples" / "torcs"
    rewrite(root / "docs" / "torcs.md",
            printed_tables([torcs / "drive", "--list-settings"]) +
            printed_tables([torcs / "torcs_server", "--list-settings"]))
    rollout = build / "examples" / "rollout"
    rewrite(root / "docs" / "mujoco.md",
            [t for task in ["hopper", "walker2d", "halfcheetah", "swimmer", "humanoid"]
             for t in printed_tables([rollout, "--env", task, "--list-settings"])])


if __name__ == "__main__":
    main()
