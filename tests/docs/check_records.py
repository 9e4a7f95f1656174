#!/usr/bin/env python3
"""Fails if a committed record names a path of the machine that made it, so that results/ reads the same in every
clone: a record names the project's files by their paths in the project (examples/experiments/NAME.json) and a
run's files by their paths in its record (runs/ID, eval.csv).

  check_records.py RESULTS_DIR

Every string in a JSON record that is an absolute path is refused, and so is an absolute path under a home, /tmp,
/work, /mnt or /srv folder in a report (report.md)."""
import json
import pathlib
import re
import sys

MACHINE_PATH = re.compile(r"(?<![\w.~/-])/(?:home|root|tmp|work|mnt|srv|Users)/\S*")


def absolute_strings(value, key=""):
    """(key path, string) of every string in a parsed JSON value that is an absolute path."""
    if isinstance(value, str):
        if value.startswith("/"):
            yield key, value
    elif isinstance(value, dict):
        for name, item in value.items():
            yield from absolute_strings(item, f"{key}.{name}" if key else name)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from absolute_strings(item, f"{key}[{i}]")


def main(results: pathlib.Path) -> int:
    if not results.is_dir():
        print(f"check_records: {results}: no such directory", file=sys.stderr)
        return 2
    found = []
    records = reports = 0
    for path in sorted(results.rglob("*.json")):
        records += 1
        for key, text in absolute_strings(json.loads(path.read_text(encoding="utf-8"))):
            found.append(f"{path.relative_to(results)}: {key} is the machine path '{text}'")
    for path in sorted(results.rglob("*.md")):
        reports += 1
        for line_number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
            for match in MACHINE_PATH.finditer(line):
                found.append(f"{path.relative_to(results)}:{line_number}: the machine path '{match.group()}'")
    for problem in found:
        print(f"check_records: {problem}", file=sys.stderr)
    if found:
        return 1
    print(f"check_records: {records} JSON records and {reports} reports name no machine path")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        sys.exit(2)
    sys.exit(main(pathlib.Path(sys.argv[1])))
