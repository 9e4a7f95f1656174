#!/usr/bin/env python3
"""Fails unless every test a document names exists, so that a page which cites tests as its evidence
(docs/guarantees.md) cannot keep citing one that was renamed or removed.

  check_test_names.py DOCUMENT TESTS_DIR

In DOCUMENT, a code span of four or more words with no '(' , '::' or '--' is a Catch2 test case's name and must
appear as a string literal in a source file under TESTS_DIR; a code span `example.NAME`, `docs.NAME`,
`tsan.NAME` or `fuzz.NAME` (a trailing '*' matches any ending) is a ctest entry and must be the NAME of an add_test or a
mapg_*_test call in a CMake file under TESTS_DIR."""
import pathlib
import re
import sys


def main(document: pathlib.Path, tests: pathlib.Path) -> int:
    text = document.read_text(encoding="utf-8")
    spans = re.findall(r"`([^`\n]+)`", text)
    sources = "\n".join(p.read_text(encoding="utf-8") for p in tests.rglob("*") if p.suffix in {".cpp", ".hpp"})
    cmake = "\n".join(p.read_text(encoding="utf-8") for p in tests.rglob("*")
                      if p.name == "CMakeLists.txt" or p.suffix == ".cmake")
    entries = set(re.findall(r"add_test\(NAME\s+([\w.]+)", cmake))
    entries |= set(re.findall(r"mapg_\w+_test\(\s*([\w.]+)", cmake))

    missing = []
    cases = entries_checked = 0
    for span in spans:
        if re.fullmatch(r"(example|docs|tsan|fuzz)\.[\w*]+", span):
            entries_checked += 1
            pattern = re.escape(span).replace(r"\*", r"\w*")
            if not any(re.fullmatch(pattern, entry) for entry in entries):
                missing.append(f"ctest entry `{span}`")
        elif len(span.split()) >= 4 and not any(mark in span for mark in ("(", "::", "--")):
            cases += 1
            if f'"{span}"' not in sources:
                missing.append(f"test case `{span}`")
    for name in missing:
        print(f"{document}: names the {name}, which no test under {tests} defines")
    if cases == 0:
        print(f"{document}: names no test case; the check would prove nothing")
        return 1
    print(f"{document}: {cases} test cases and {entries_checked} ctest entries named, {len(missing)} missing")
    return 1 if missing else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])))
