#!/usr/bin/python3
"""The size budget: no C++ function body longer than 80 lines (docs/design.md, "Size budget").

Scans the tracked .cc and .h files, finds every function definition at namespace or class scope
(a brace block opened after a parameter list, not a control statement, a lambda inside another
function or an initialiser), and counts the lines from its signature's first line to its closing
brace. Test sources (tests/) are not held to the budget: a table-driven test is long by design.

usage: function_lengths.py [ROOT] [--limit N] [--all]
  prints each function over the limit as FILE:LINE: NAME (N lines) and exits 1 if there is one;
  --all lists every function's length, longest first.
"""
import argparse
import re
import subprocess
import sys

CONTAINER = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace\b|class\b|struct\b|union\b|enum\b|extern\s+\"C\")")
CONTROL = re.compile(r"\b(if|for|while|switch|catch|do|else|try)\s*(\(|\{|$)")


def strip(text):
    """The source with comments, string and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def header_of(code, brace):
    """The text before an opening brace back to the previous ';', '{' or '}' (its statement head)."""
    j = brace - 1
    depth = 0
    while j >= 0:
        ch = code[j]
        if ch == ")":
            depth += 1
        elif ch == "(":
            depth -= 1
        elif depth == 0 and ch in ";{}":
            break
        j -= 1
    return j + 1, code[j + 1:brace]


def is_function(head):
    """A statement head that opens a function body."""
    h = " ".join(head.split())
    if not h or CONTAINER.match(h) or "=" in h.split("(")[0] and "operator" not in h:
        return False
    if CONTROL.search(h.split("(")[0] + ("(" if "(" in h else "")) or h.endswith("]") or h.startswith("["):
        return False
    # The parameter list closes before the body (qualifiers, an initialiser list or -> type after).
    return bool(re.search(r"\)\s*(const|noexcept|override|final|mutable|->[^{]*|:[^{]*|\s)*$", h)) and "(" in h


def functions(code):
    """(first line, last line, name) of each function defined outside any function body."""
    stack, found = [], []  # stack: one entry per open brace, True where a function body opened
    for i, ch in enumerate(code):
        if ch == "{":
            start, head = header_of(code, i)
            inside = any(stack)
            func = not inside and is_function(head)
            stack.append(func)
            if func:
                name = re.findall(r"([~\w:]+(?:operator\W+)?)\s*\(", head)
                found.append([code.count("\n", 0, start + len(head) - len(head.lstrip())) + 1, None,
                              name[0] if name else "?", len(stack)])
        elif ch == "}" and stack:
            if stack.pop() and found and found[-1][1] is None and found[-1][3] == len(stack) + 1:
                found[-1][1] = code.count("\n", 0, i) + 1
    return [(a, b, name) for a, b, name, _ in found if b is not None]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("root", nargs="?", default=".")
    p.add_argument("--limit", type=int, default=80)
    p.add_argument("--all", action="store_true")
    a = p.parse_args()
    files = subprocess.run(["git", "-C", a.root, "ls-files", "*.cc", "*.h"], capture_output=True, text=True,
                           check=True).stdout.split()
    rows = []
    for f in files:
        if f.startswith("tests/"):
            continue
        code = strip(open(f"{a.root}/{f}", encoding="utf-8", errors="replace").read())
        rows += [(last - first + 1, f, first, name) for first, last, name in functions(code)]
    rows.sort(reverse=True)
    over = [r for r in rows if r[0] > a.limit]
    for lines, f, line, name in rows if a.all else over:
        print(f"{f}:{line}: {name} ({lines} lines)")
    print(f"{len(rows)} functions in {len(files)} files; {len(over)} over {a.limit} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
