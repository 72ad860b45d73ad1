#!/usr/bin/python3
"""docs/adding_a_learner.md, followed step by step: the page's files are written out of its code
blocks into a temporary folder, its shell commands run there in order against the g2p build
folder, and what they print is checked (the learner builds, registers, passes the conformance
suite, trains and is evaluated).

usage: adding_a_learner_test.py REPO_ROOT G2P_BUILD_FOLDER
"""
import os
import re
import subprocess
import sys
import tempfile

root, build = sys.argv[1], os.path.abspath(sys.argv[2])
page = open(os.path.join(root, "docs", "adding_a_learner.md"), encoding="utf-8").read()
blocks = re.findall(r"^```(\w+)(?: (\S+))?\n(.*?)^```$", page, re.M | re.S)
files = [(path, body) for lang, path, body in blocks if path]
commands = [line for lang, path, body in blocks if lang == "sh" for line in body.splitlines() if line.strip()]
if not files or not commands:
    sys.exit(f"docs/adding_a_learner.md: expected files (```cpp PATH) and commands (```sh), found {len(files)} and {len(commands)}")

# What each command must print (its exit status must be 0 in every case).
EXPECT = {
    "toy_conformance": [r"\[  PASSED  \] 7 tests", r"\[  SKIPPED \] 4 tests"],
    " learners": [r"^toy_bc +the tutorial's learner", r"^act "],
    " train ": [r"trained toy_bc on 5 demos of bowl_on_plate"],
    " eval ": [r"bowl_on_plate \(libero\), policy toy/run: success \d/4"],
}

failed = 0
with tempfile.TemporaryDirectory() as work:
    for path, body in files:
        os.makedirs(os.path.dirname(os.path.join(work, path)), exist_ok=True)
        with open(os.path.join(work, path), "w", encoding="utf-8") as f:
            f.write(body)
    env = dict(os.environ, G2P_BUILD=build)
    for command in commands:
        r = subprocess.run(command, shell=True, cwd=work, env=env, capture_output=True, text=True)
        out = r.stdout + r.stderr
        problems = [] if r.returncode == 0 else [f"exit {r.returncode}"]
        for key, patterns in EXPECT.items():
            if key in command:
                problems += [f"no line matching {p!r}" for p in patterns if not re.search(p, out, re.M)]
        print(f"{'ok' if not problems else 'FAILED'}: {command}")
        if problems:
            failed += 1
            logs = [os.path.join(work, "toy", n) for n in ("configure.log", "build.log")]
            print("  " + "; ".join(problems) + "\n" + out[-3000:])
            for log in logs:
                if os.path.exists(log):
                    print(f"--- {os.path.basename(log)} (tail)\n" + open(log).read()[-3000:])
            break
sys.exit(1 if failed else 0)
