#!/usr/bin/python3
"""Every relative link in the repository's Markdown files resolves to a file or folder.

usage: check_links.py [ROOT]   (prints each dead link as FILE: TARGET; exits 1 if there is one)
"""
import os
import re
import subprocess
import sys

root = sys.argv[1] if len(sys.argv) > 1 else "."
files = subprocess.run(["git", "-C", root, "ls-files", "*.md"], capture_output=True, text=True, check=True).stdout.split()
dead = 0
for f in files:
    text = open(os.path.join(root, f), encoding="utf-8").read()
    for m in re.finditer(r"\]\(([^)\s]+)\)", text):
        target = m.group(1)
        if re.match(r"^(https?:|mailto:|#)", target):
            continue
        path = os.path.normpath(os.path.join(root, os.path.dirname(f), target.split("#")[0]))
        if not os.path.exists(path):
            print(f"{f}: {target}")
            dead += 1
print(f"{len(files)} Markdown files, {dead} dead relative links")
sys.exit(1 if dead else 0)
