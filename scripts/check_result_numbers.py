#!/usr/bin/python3
"""Every number in the tables of results/**/README.md appears in the generated files it cites.

A results README is prose written by hand beside reports the program generated; its tables restate
figures from those reports. This check keeps them honest: each number in a table row (not the
header) must equal, up to the digits the README shows, a number in one of the generated files the
README links to (report.md, report.csv, run.txt, ... under results/; a linked folder contributes
every file in it). A count "37/50" is checked as 37/50 = 74 %, since the reports give rates.
A README of measurements whose generated files were never kept says so in a line
`<!-- no generated files -->`; its tables cannot be checked, and the check reports it as skipped.
Numbers that are the protocol's own constants rather than measurements (a floor's "≥ 60 %") are
marked in the README by a leading comparison sign and are not checked.

usage: check_result_numbers.py [ROOT]   (prints each unmatched number; exits 1 if there is one)
"""
import os
import re
import sys

NUMBER = re.compile(r"(?<![\w.,])[-−+]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?")
COUNT = re.compile(r"(?<![\w.])(\d+)/(\d+)(?![\w.])")
CONSTANT = re.compile(r"[≥≤<>]\s*[-−+]?\d+(?:\.\d+)?")
LINK = re.compile(r"\]\(([^)\s]+)\)")


def value_of(text):
    return float(text.replace("−", "-").replace(",", ""))


def numbers_in(text):
    return [value_of(m.group(0)) for m in NUMBER.finditer(text)]


def linked_paths(readme):
    """The relative link targets of a Markdown file, as paths."""
    for m in LINK.finditer(open(readme, encoding="utf-8").read()):
        target = m.group(1).split("#")[0]
        if target and not re.match(r"^(https?:|mailto:)", target):
            yield os.path.normpath(os.path.join(os.path.dirname(readme), target))


def cited_text(readme, results_root, seen=None):
    """The text of every generated file under results/ the README links to; a linked README
    contributes the files it cites in turn (an index restates its folders' figures)."""
    seen = set() if seen is None else seen
    texts = []
    for path in linked_paths(readme):
        if not path.startswith(results_root) or path in seen:
            continue
        seen.add(path)
        if os.path.isdir(path):
            files = [os.path.join(path, f) for f in sorted(os.listdir(path))]
        else:
            files = [path]
        for f in files:
            if f.endswith("README.md"):
                if os.path.isfile(f) and f != readme:
                    texts += cited_text(f, results_root, seen)
            elif os.path.isfile(f):
                texts.append(open(f, encoding="utf-8", errors="replace").read())
    return texts


def matches(value, digits, cited):
    """value, shown with `digits` decimals, is some cited number rounded to that many."""
    tolerance = 0.5 * 10 ** -digits + 1e-9
    return any(abs(c - value) <= tolerance for c in cited)


def unmatched_in_row(row, cited, literal):
    """The numbers of one table row that no cited file holds."""
    row = CONSTANT.sub(" ", row)
    missing = []
    for m in COUNT.finditer(row):
        num, den = int(m.group(1)), int(m.group(2))
        as_rate = den and any(abs(c - 100.0 * num / den) < 0.05 + 1e-9 for c in cited)
        if not as_rate and not re.search(rf"(?<![\w.]){num}/{den}(?![\w.])", literal):
            missing.append(m.group(0))
    row = COUNT.sub(" ", row)
    for m in NUMBER.finditer(row):
        text = m.group(0)
        digits = len(text.split(".")[1]) if "." in text else 0
        if not matches(value_of(text), digits, cited):
            missing.append(m.group(0))
    return missing


def table_rows(text):
    """Body rows of every Markdown table: lines starting with '|', after each header's rule."""
    rows, in_body = [], False
    for line in text.splitlines():
        if not line.startswith("|"):
            in_body = False
            continue
        if re.match(r"^\|[\s:|-]+\|$", line):
            in_body = True
            continue
        if in_body:
            rows.append(line)
    return rows


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "."
    results_root = os.path.normpath(os.path.join(root, "results"))
    bad = checked = 0
    skipped = []
    for folder, _, files in sorted(os.walk(results_root)):
        if "README.md" not in files:
            continue
        readme = os.path.join(folder, "README.md")
        if "<!-- no generated files -->" in open(readme, encoding="utf-8").read():
            skipped.append(os.path.relpath(readme, root))
            continue
        literal = "\n".join(cited_text(readme, results_root))
        cited = set(numbers_in(literal))
        for row in table_rows(open(readme, encoding="utf-8").read()):
            # The first cell names the row (a learner, a method, a task, a folder); not a measurement.
            cells = row.strip("|").split("|")
            body = "|".join(cells[1:])
            checked += 1
            for n in unmatched_in_row(body, cited, literal):
                print(f"{os.path.relpath(readme, root)}: {n} in: {row.strip()}")
                bad += 1
    for r in skipped:
        print(f"skipped: {r} (no generated files kept; its tables are not checked)")
    print(f"{checked} table rows in results/, {bad} numbers not found in the files they cite")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
