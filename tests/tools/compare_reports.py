#!/usr/bin/env python3
"""Compare the numbers of a regenerated report with a committed one.

Usage: tests/tools/compare_reports.py REV [FOLDER]   (default folder: reports)
       tests/tools/compare_reports.py OLD_FOLDER NEW_FOLDER

For every file of FOLDER that differs from its version at git revision REV: the CSV and HTML
files are split into tokens and every pair of numeric tokens compared; prints the file, the
number of numbers that changed and the largest relative change |a - b| / max(|a|, |b|).
Figures (PNG, SVG) are listed as changed bytes only. Used to show that a refactor leaves
every result unchanged to round-off (issue 17).
"""
import re
import subprocess
import sys
from pathlib import Path

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def numbers(text):
    return [float(x) for x in NUMBER.findall(text)]


def main():
    rev = sys.argv[1]
    folder = Path(sys.argv[2] if len(sys.argv) > 2 else "reports")
    worst = 0.0
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        try:
            if Path(rev).is_dir():
                old = (Path(rev) / path.relative_to(folder)).read_bytes()
            else:
                old = subprocess.run(
                    ["git", "show", f"{rev}:{path.as_posix()}"],
                    capture_output=True, check=True,
                ).stdout
        except (subprocess.CalledProcessError, FileNotFoundError):
            print(f"{path}: new file")
            continue
        new = path.read_bytes()
        if old == new:
            continue
        if path.suffix in (".csv", ".html", ".md", ".json"):
            a, b = numbers(old.decode()), numbers(new.decode())
            if len(a) != len(b):
                print(f"{path}: {len(a)} -> {len(b)} numbers (structure changed)")
                continue
            changed = [(x, y) for x, y in zip(a, b) if x != y]
            rel = max(
                (abs(x - y) / max(abs(x), abs(y)) for x, y in changed), default=0.0
            )
            worst = max(worst, rel)
            print(f"{path}: {len(changed)} of {len(a)} numbers changed, largest relative change {rel:.3e}")
        else:
            print(f"{path}: bytes changed")
    print(f"largest relative change of any number: {worst:.3e}")


if __name__ == "__main__":
    main()
