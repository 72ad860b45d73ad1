#!/usr/bin/python3
"""scripts/check_result_numbers.py on a small results/ tree: it passes a README whose tables restate
the cited report, and fails one number that the report does not hold, whichever way it is written.

usage: result_numbers_test.py REPO_ROOT
"""
import os
import subprocess
import sys
import tempfile

script = os.path.join(sys.argv[1], "scripts", "check_result_numbers.py")
REPORT = "| Target-Only | 74.0 ± 0.0 (1 seed) [paper 85.2 ± 1.8] |\nOurs − Target-Only −1.1 [−5.1, 2.9]\n"
HEADER = "# A\n\n[report](run/report.md)\n\n| method | bottle | note |\n| --- | --- | --- |\n"
CASES = [
    ("the report's figures", "| Target-Only | 74 % (37/50) | paper 85.2 |\n| Ours − TO | −1.1 [−5.1, +2.9] | |\n", 0),
    ("a floor's constant", "| Target-Only | 74 % | ≥ 60 % |\n", 0),
    ("a mean the report lacks", "| Target-Only | 76 % | |\n", 1),
    ("a count whose rate it lacks", "| Target-Only | 38/50 | |\n", 1),
    ("a digit more than it shows", "| Target-Only | 74.04 | |\n", 1),
    ("a sign flipped", "| Ours − TO | +1.1 | |\n", 1),
    ("a README that keeps no generated files, skipped", "<!-- no generated files -->\n| Target-Only | 76 % | |\n", 0),
]
failed = 0
for name, rows, expected in CASES:
    with tempfile.TemporaryDirectory() as root:
        os.makedirs(os.path.join(root, "results", "a", "run"))
        with open(os.path.join(root, "results", "a", "run", "report.md"), "w") as f:
            f.write(REPORT)
        with open(os.path.join(root, "results", "a", "README.md"), "w") as f:
            f.write(HEADER + rows)
        r = subprocess.run([sys.executable, script, root], capture_output=True, text=True)
        status = "ok" if r.returncode == expected else "FAILED"
        failed += status != "ok"
        print(f"{status}: {name}: exit {r.returncode} (expected {expected})\n{r.stdout}")
sys.exit(1 if failed else 0)
