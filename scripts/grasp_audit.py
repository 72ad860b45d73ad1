#!/usr/bin/env python3
"""Audits extracted grasps against the simulator's /truth/contacts by a rule of its own.

`g2p extract` scores its intervals one-to-one (ScoreIntervals: the same hand, contact frames within
0.5 s and overlapping intervals, greedy by onset gap), so a hold that a tracking dropout split into
two kept grasps counts one of them as false. This audit reads only the files: a kept grasp
(labels /grasps) is true when a true contact of the same recording and hand began within
`--window` seconds of its contact frame t_c; a true contact is found when a kept grasp is true by
it. It prints both rules pooled and per labels file, then every grasp no truth explains and every
true contact no grasp found, for reading.

Usage: grasp_audit.py [--window S] [--min-precision P] [--min-recall R] LABELS.h5 ...
Each labels file's recordings are read from the folder its /recordings names resolve in: the
labels file's own folder, or the folder given as LABELS.h5:RECORDINGS_DIR. Exits 1 when the pooled
precision or recall falls below the minimum given; 2 on a file it cannot read.
"""
import argparse
import os
import sys

import h5py


def fail(message):
    print(f"grasp_audit: {message}", file=sys.stderr)
    sys.exit(2)


def read_pair(arg):
    labels, _, rec_dir = arg.partition(":")
    rec_dir = rec_dir or os.path.dirname(os.path.abspath(labels))
    try:
        with h5py.File(labels, "r") as f:
            names = [n.decode() for n in f["recordings"][()]]
            g = {k: f["grasps/" + k][()] for k in ("recording", "hand", "t_c", "t_r")}
    except (OSError, KeyError) as e:
        fail(f"{labels}: not a g2p.labels/1 file with /recordings and /grasps ({e})")
    truth = []
    for name in names:
        path = os.path.join(rec_dir, name)
        try:
            with h5py.File(path, "r") as r:
                truth.append((r["truth/contacts"][()], float(r.attrs["fps"])))
        except (OSError, KeyError) as e:
            fail(f"{path}: a recording of {labels} without /truth/contacts or fps ({e})")
    grasps = [(int(g["recording"][k]), int(g["hand"][k]), int(g["t_c"][k]), int(g["t_r"][k]))
              for k in range(len(g["t_c"]))]
    return names, grasps, truth


def audit(grasps, truth, window):
    """(kept, true kept, contacts, found, unexplained grasps, missed contacts) under the window rule."""
    def near(g, rec, c):
        return g[0] == rec and g[1] == int(c["hand"]) and abs(g[2] - int(c["t_contact"])) <= window * truth[rec][1]
    unexplained = [g for g in grasps if not any(near(g, g[0], c) for c in truth[g[0]][0])]
    missed = [(rec, c) for rec, (contacts, _) in enumerate(truth) for c in contacts
              if not any(near(g, rec, c) for g in grasps)]
    contacts = sum(len(c) for c, _ in truth)
    return len(grasps), len(grasps) - len(unexplained), contacts, contacts - len(missed), unexplained, missed


def one_to_one(grasps, truth, window):
    """Matched pairs under extract's rule: one truth per grasp, intervals overlapping."""
    pairs = []
    for i, (rec, hand, t_c, t_r) in enumerate(grasps):
        contacts, fps = truth[rec]
        for j, c in enumerate(contacts):
            gap = abs(t_c - int(c["t_contact"]))
            overlap = min(t_r, int(c["t_release"])) >= max(t_c, int(c["t_contact"]))
            if hand == int(c["hand"]) and gap <= window * fps and overlap:
                pairs.append((gap, i, (rec, j)))
    used_g, used_t, matched = set(), set(), 0
    for _, i, j in sorted(pairs):
        if i not in used_g and j not in used_t:
            used_g.add(i), used_t.add(j)
            matched += 1
    return matched


def ratio(a, b):
    return a / b if b else float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("labels", nargs="+")
    p.add_argument("--window", type=float, default=0.5, help="seconds between t_c and a true contact's onset")
    p.add_argument("--min-precision", type=float, default=0.0)
    p.add_argument("--min-recall", type=float, default=0.0)
    a = p.parse_args()
    pooled = [0, 0, 0, 0, 0]
    print(f"{'labels':<28} {'kept':>5} {'true':>5} {'prec':>6} {'truth':>6} {'found':>6} {'recall':>6} "
          f"{'1:1 prec':>8} {'1:1 rec':>8}")
    listing = []
    for arg in a.labels:
        names, grasps, truth = read_pair(arg)
        kept, true, contacts, found, unexplained, missed = audit(grasps, truth, a.window)
        matched = one_to_one(grasps, truth, a.window)
        for i, v in enumerate((kept, true, contacts, found, matched)):
            pooled[i] += v
        print(f"{os.path.basename(arg.partition(':')[0]):<28} {kept:>5} {true:>5} {ratio(true, kept):>6.3f} "
              f"{contacts:>6} {found:>6} {ratio(found, contacts):>6.3f} {ratio(matched, kept):>8.3f} "
              f"{ratio(matched, contacts):>8.3f}")
        listing += [f"  unexplained grasp: {names[g[0]]} hand {g[1]} frames {g[2]}-{g[3]}" for g in unexplained]
        listing += [f"  missed contact: {names[r]} hand {int(c['hand'])} object {int(c['object'])} frames "
                    f"{int(c['t_contact'])}-{int(c['t_release'])}" for r, c in missed]
    kept, true, contacts, found, matched = pooled
    precision, recall = ratio(true, kept), ratio(found, contacts)
    print(f"{'pooled':<28} {kept:>5} {true:>5} {precision:>6.3f} {contacts:>6} {found:>6} {recall:>6.3f} "
          f"{ratio(matched, kept):>8.3f} {ratio(matched, contacts):>8.3f}")
    print("\n".join(listing))
    sys.exit(0 if precision >= a.min_precision and recall >= a.min_recall else 1)


if __name__ == "__main__":
    main()
