#!/usr/bin/python3
"""Where the hand was when the gripper first closed, per demo of a demos file: scripted demos
(`g2p demos`) or a policy's recorded rollouts (`g2p eval --record`), side by side.

For each demo: the step of the first close command, the hand's offset from the grasped object's
origin (mm, world axes), the angle between the hand's closing direction and the object's y axis
(degrees, signed, about the vertical, folded into [-90, 90): a parallel gripper is the same under
a half turn), how far the hand has turned about the vertical since the first step, and whether
the demo succeeded (a reward of 1 anywhere). A summary line gives the spread of each, one line
the successes by the size of that angle (under 10°, 10-30°, 30° and more), and one how the turn
follows the object: the correlation and slope of the hand's turn against the turn the object's
yaw asked for at the first step (the scripted demonstrator: r ≈ 1, slope ≈ 1; a policy that
ignores the object's yaw: r ≈ 0, however precisely it reproduces the turns of the demos it
trained on — evaluate it on those demos' seeds and on new ones to tell memory from reading), and
one how the position follows: per horizontal axis, the correlation and slope of where the hand
closes against where the object stood at the first step (a demonstrator that reads the scene:
r ≈ 1, slope ≈ 1; a policy that closes at the demos' average place: slope ≈ 0).
With --memory DEMOS.h5 (the demos a policy trained on), one more line: the correlation of each
demo's turn with the turn of the training demo whose layout (every object's x, y at the first
step) is nearest — high where a policy looks its turn up by the scene's layout. The object is
the one nearest the hand at the first close in most demos, unless --object names its index in
`states` (joints 7, width 1, then 7 numbers per object: position, quaternion wxyz).

usage: grasp_at_close.py FILE.h5 [FILE.h5 ...] [--object I] [--memory DEMOS.h5] [--quiet]
"""
import argparse
import sys

import h5py
import numpy as np


def rotation_of_axis_angle(w):
    a = np.linalg.norm(w)
    if a < 1e-12:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def rotation_of_quaternion(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def yaw_between(a, b):
    """Signed angle (degrees) from a to b projected on the horizontal plane."""
    return float(np.degrees(np.arctan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])))


def demos(path):
    with h5py.File(path, "r") as f:
        for i in range(len(f["data"])):
            d = f[f"data/demo_{i}"]
            states = d["states"][()]
            objects = (states.shape[1] - 8) // 7
            yield {"poses": states[:, 8:8 + 7 * objects].reshape(len(states), objects, 7),
                   "gripper": d["actions"][:, 6], "ee_pos": d["obs/ee_pos"][()], "ee_ori": d["obs/ee_ori"][()],
                   "success": bool(d["rewards"][()].max() > 0)}


def first_close(d):
    closed = np.nonzero(d["gripper"] > 0)[0]
    return int(closed[0]) if len(closed) else None


def nearest_object(all_demos):
    votes = {}
    for d in all_demos:
        t = first_close(d)
        if t is not None:
            o = int(np.argmin(np.linalg.norm(d["poses"][t, :, :3] - d["ee_pos"][t], axis=1)))
            votes[o] = votes.get(o, 0) + 1
    return max(votes, key=votes.get) if votes else 0


def folded(angle):
    """An angle between two axes of a half-turn-symmetric grip, in degrees within [-90, 90)."""
    return ((angle + 90) % 180) - 90


def grasp_row(d, o):
    t = first_close(d)
    if t is None:
        return None
    closing = rotation_of_axis_angle(d["ee_ori"][t])[:, 1]
    closing_at_start = rotation_of_axis_angle(d["ee_ori"][0])[:, 1]
    return {"step": t, "offset_mm": 1000 * (d["ee_pos"][t] - d["poses"][t, o, :3]),
            "yaw_to_object": folded(yaw_between(rotation_of_quaternion(d["poses"][t, o, 3:])[:, 1], closing)),
            "turned": yaw_between(closing_at_start, closing),
            "asked": folded(yaw_between(closing_at_start, rotation_of_quaternion(d["poses"][0, o, 3:])[:, 1])),
            "hand_xy": d["ee_pos"][t][:2], "object_xy": d["poses"][0, o, :2],
            "success": d["success"]}


UNDETERMINED = "undetermined (fewer than 3 closes, or no spread)"


def correlation(a, b, resamples=2000):
    """corr(a, b) and its 95 % bootstrap interval over the demos (a fixed seed: the same file, the
    same interval), as text; UNDETERMINED for fewer than 3 pairs or a constant side."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    spread = lambda i: a[i].std() > 1e-9 and b[i].std() > 1e-9
    if len(a) < 3 or not spread(slice(None)):
        return UNDETERMINED
    rng = np.random.default_rng(0)
    draws = (rng.integers(0, len(a), len(a)) for _ in range(resamples))
    lo, hi = np.percentile([np.corrcoef(a[i], b[i])[0, 1] for i in draws if spread(i)], [2.5, 97.5])
    return f"r {np.corrcoef(a, b)[0, 1]:+.2f} [{lo:+.2f}, {hi:+.2f}]"


def layout(d):
    """Every object's x, y at the first step: the scene's arrangement."""
    return d["poses"][0, :, :2].reshape(-1)


def follows(closed):
    """How the turn follows the turn the object asked for at the start: r, interval and slope."""
    asked, turned = [r["asked"] for r in closed], [r["turned"] for r in closed]
    r = correlation(asked, turned)
    return r if r == UNDETERMINED else f"{r}, slope {np.polyfit(asked, turned, 1)[0]:+.2f}"


def follows_position(closed):
    """Per horizontal axis: how the closing hand's position follows the object's at the start."""
    parts = []
    for axis, name in enumerate("xy"):
        at = [r["object_xy"][axis] for r in closed]
        hand = [r["hand_xy"][axis] for r in closed]
        r = correlation(at, hand)
        if r != UNDETERMINED:
            r += f", slope {np.polyfit(at, hand, 1)[0]:+.2f}"
        residual = 1000 * np.std(np.asarray(hand) - np.asarray(at))
        parts.append(f"{name} {r}, residual {residual:.1f} mm")
    return "; ".join(parts)


def follows_memory(all_demos, rows, memory, o):
    """How each turn follows the turn of the memory demo whose layout is nearest."""
    remembered = [(layout(d), r["turned"]) for d, r in ((d, grasp_row(d, o)) for d in memory) if r]
    if not remembered:
        return UNDETERMINED
    layouts = np.array([at for at, _ in remembered])
    if layouts.shape[1] != len(layout(all_demos[0])):
        sys.exit("--memory: its scenes hold another number of objects than the recordings'")
    pairs = [(r["turned"], remembered[int(np.argmin(np.linalg.norm(layouts - layout(d), axis=1)))][1])
             for d, r in zip(all_demos, rows) if r]
    return correlation([t for t, _ in pairs], [m for _, m in pairs])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("files", nargs="+")
    p.add_argument("--object", type=int, default=None)
    p.add_argument("--quiet", action="store_true", help="the summary lines only")
    p.add_argument("--memory", default=None, help="the demos a policy trained on: does its turn follow theirs?")
    args = p.parse_args()
    memory = list(demos(args.memory)) if args.memory else None
    for path in args.files:
        all_demos = list(demos(path))
        o = args.object if args.object is not None else nearest_object(all_demos)
        rows = [grasp_row(d, o) for d in all_demos]
        closed = [r for r in rows if r]
        if not args.quiet:
            for i, r in enumerate(rows):
                if r is None:
                    print(f"{path} demo_{i}: never closed")
                    continue
                off = " ".join(f"{v:+.0f}" for v in r["offset_mm"])
                print(f"{path} demo_{i}: close at step {r['step']}, offset [{off}] mm, "
                      f"yaw to object {r['yaw_to_object']:+.0f}°, turned {r['turned']:+.0f}°, "
                      f"{'success' if r['success'] else 'failure'}")
        if not closed:
            print(f"{path}: no demo closed the gripper")
            continue
        off = np.array([r["offset_mm"] for r in closed])
        turned = np.array([r["turned"] for r in closed])
        err = np.array([abs(r["yaw_to_object"]) for r in closed])
        ok = np.array([r["success"] for r in closed])
        print(f"{path}: object {o}, {len(closed)}/{len(rows)} demos closed, {sum(r['success'] for r in rows)} succeeded; "
              f"offset std x {off[:, 0].std():.0f} y {off[:, 1].std():.0f} z {off[:, 2].std():.0f} mm; "
              f"yaw error median {np.median(err):.0f}° (max {err.max():.0f}°); "
              f"turned {turned.min():+.0f}° to {turned.max():+.0f}°")
        bins = {"under 10°": (err < 10), "10-30°": (err >= 10) & (err < 30), "30° and more": (err >= 30)}
        print(f"{path}: successes by yaw error: " +
              ", ".join(f"{label} {ok[m].sum()}/{m.sum()}" for label, m in bins.items()))
        print(f"{path}: turn against the object's yaw at the first step: {follows(closed)}")
        print(f"{path}: hand at the close against the object at the first step: {follows_position(closed)}")
        if memory is not None:
            print(f"{path}: turn against the turn of the nearest-layout demo of {args.memory}: "
                  f"{follows_memory(all_demos, rows, memory, o)}")


if __name__ == "__main__":
    main()
