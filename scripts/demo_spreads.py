#!/usr/bin/python3
"""How alike the demos of a demos file are: the spread of their lengths and of the grasp the
hand makes, for telling a consistent operator's demos from a diverse one's (`g2p demos
--operator`).

Per file, one line: the demos' length in steps (mean, standard deviation, range), the step of the
first close command (mean, standard deviation), and the hand's yaw about the vertical at that
close in the world frame — a parallel gripper's closing direction, folded into [-90, 90) since a
half turn grips the same — as its circular standard deviation in degrees (of the doubled angle,
halved). The yaw a scene decides (the cream cheese's turn in the wide profile) spreads under any
operator; a yaw no observation decides (a round bottle's, a tomato's) spreads only if the operator
draws it anew.

usage: demo_spreads.py FILE.h5 [FILE.h5 ...]
"""
import sys

import h5py
import numpy as np

from grasp_at_close import first_close, folded, rotation_of_axis_angle


def circular_std_deg(angles_deg):
    """Circular standard deviation of angles repeating every 180°, in degrees."""
    doubled = np.radians(2 * np.asarray(angles_deg))
    r = np.hypot(np.cos(doubled).mean(), np.sin(doubled).mean())
    return float(np.degrees(np.sqrt(-2 * np.log(max(r, 1e-12))) / 2))


def spreads(path):
    lengths, closes, yaws = [], [], []
    with h5py.File(path, "r") as f:
        if "data" not in f:
            sys.exit(f"{path}: no group data/ (expected a demos file of g2p demos)")
        for name in sorted(f["data"], key=lambda n: int(n.split("_")[-1])):
            d = f["data"][name]
            for key in ("actions", "obs/ee_ori"):
                if key not in d:
                    sys.exit(f"{path}: data/{name} has no {key} (expected a demos file of g2p demos)")
            lengths.append(len(d["actions"]))
            t = first_close({"gripper": d["actions"][:, 6]})
            if t is None:
                continue
            closing = rotation_of_axis_angle(d["obs/ee_ori"][t])[:, 1]
            closes.append(t)
            yaws.append(folded(float(np.degrees(np.arctan2(-closing[0], closing[1])))))
    if not lengths:
        sys.exit(f"{path}: no demos")
    lengths = np.array(lengths)
    line = (f"{path}: {len(lengths)} demos, length {lengths.mean():.1f} ± {lengths.std():.1f} steps "
            f"({lengths.min()}-{lengths.max()})")
    if closes:
        line += (f"; first close at step {np.mean(closes):.1f} ± {np.std(closes):.1f}; "
                 f"grasp yaw spread {circular_std_deg(yaws):.1f}°")
    return line


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 else 2)
    for path in sys.argv[1:]:
        print(spreads(path))


if __name__ == "__main__":
    main()
