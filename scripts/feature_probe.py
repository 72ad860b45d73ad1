#!/usr/bin/python3
"""Do a backbone's frozen features tell an object's yaw, or where it stands? A linear probe on a
demos feature cache.

Reads a cache made by `g2p features --demos DEMOS.h5` (the policy camera's frames before each
grasp; docs/formats.md) and the demos file it was made from, and regresses the object's yaw at
each frame from the features by ridge regression, cross-validated by demo (no demo's frames on
both sides; the ridge strength chosen inside each training fold). The target is
(cos kθ, sin kθ) with k = --symmetry (2 by default: a box under a parallel grip is the same
after a half turn), so the error is an angle folded into [0, 90°] for k = 2. Each pooling of the
[C, 16, 16] features a learner may see is probed — the mean, the 4×4 and 8×8 average-pooled grids
and the full map — beside the constant that knows no image (the training folds' mean yaw).
With --target position the probe regresses the object's x, y on the table instead (metres, the
world's axes) and its error is the distance in millimetres; the constant is the folds' mean place.

Before a grasp the demonstrator's hand has already turned to the object's yaw, and the camera
sees the hand: a probe of those frames could read the hand, not the object. So by default each
demo gives one frame, its earliest cached one, which must show the hand turned by less than 2°
since the demo's first step (cache from the demos' start with `g2p features --demos --lookback
200`); `--frames all` probes every cached frame instead (one demo weighing as many frames as it
has, the hand in view).

The object is the one nearest the hand at the first close in most demos (as grasp_at_close.py
picks it) unless --object names its index in `states`.

usage: feature_probe.py CACHE_DIR DEMOS.h5 [--object I] [--symmetry K] [--folds F] [--frames first|all]
                        [--target yaw|position]
"""
import argparse
import json
import os

import numpy as np

from grasp_at_close import demos, nearest_object, rotation_of_axis_angle, rotation_of_quaternion, yaw_between

EPISODE, FRAME = 13, 14  # columns of targets_<k>.npy
LAMBDAS = [1e-1, 1, 10, 100, 1e3, 1e4]


def load_cache(path):
    with open(os.path.join(path, "index.json")) as f:
        index = json.load(f)
    kind = index.get("settings", {}).get("kind")
    if kind != "demos":
        raise SystemExit(f"{path}/index.json: settings.kind is {kind!r}, expected 'demos' "
                         "(a cache made by g2p features --demos)")
    features = np.concatenate([np.load(os.path.join(path, s["features"])) for s in index["shards"]])
    targets = np.concatenate([np.load(os.path.join(path, s["targets"])) for s in index["shards"]])
    return index, features.astype(np.float64), targets


def yaw_of(quaternion_wxyz, k):
    """k times the angle of the object's y axis about the vertical."""
    y_axis = rotation_of_quaternion(quaternion_wxyz)[:, 1]
    return k * np.arctan2(y_axis[1], y_axis[0])


def angle_error(predicted, truth, k):
    """|θ̂ − θ| in degrees from rows of (cos kθ, sin kθ), folded by the k-fold symmetry; with k = 0
    the rows are positions (m) and the error their distance in millimetres."""
    if k == 0:
        return 1000 * np.linalg.norm(predicted - truth, axis=1)
    d = np.arctan2(predicted[:, 1], predicted[:, 0]) - np.arctan2(truth[:, 1], truth[:, 0])
    return np.degrees(np.abs(np.arctan2(np.sin(d), np.cos(d)))) / k


def ridge_predictions(x_train, y_train, x_test):
    """Ridge on standardised features through its dual (features outnumber frames), for every
    strength of LAMBDAS from one eigendecomposition of the Gram matrix: {λ: predictions}."""
    mu, sd = x_train.mean(0), x_train.std(0) + 1e-6
    a, b = (x_train - mu) / sd, (x_test - mu) / sd
    y_mean = y_train.mean(0)
    s, v = np.linalg.eigh(a @ a.T)
    cross, projected = (b @ a.T) @ v, v.T @ (y_train - y_mean)
    return {lam: cross @ (projected / (s + lam)[:, None]) + y_mean for lam in LAMBDAS}


def folds_of(episodes, n, seed):
    ids = np.random.default_rng(seed).permutation(np.unique(episodes))
    return [np.isin(episodes, f) for f in np.array_split(ids, n)]


def cross_validated_error(x, y, episodes, n_folds, k):
    errors = []
    for test in folds_of(episodes, n_folds, 0):
        train = ~test
        xt, yt = x[train], y[train]
        inner = [(v, ridge_predictions(xt[~v], yt[~v], xt[v])) for v in folds_of(episodes[train], n_folds - 1, 1)]
        lam = min(LAMBDAS, key=lambda l: np.median(np.concatenate([angle_error(p[l], yt[v], k) for v, p in inner])))
        errors.append(angle_error(ridge_predictions(xt, yt, x[test])[lam], y[test], k))
    return np.concatenate(errors)


def constant_error(y, episodes, n_folds, k):
    return np.concatenate([angle_error(np.tile(y[~t].mean(0), (t.sum(), 1)), y[t], k)
                           for t in folds_of(episodes, n_folds, 0)])


def poolings(features):
    n, c = features.shape[:2]

    def grid(p):
        return features.reshape(n, c, 16 // p, p, 16 // p, p).mean((3, 5)).reshape(n, -1)

    return {"mean": features.mean((2, 3)), "grid 4x4": grid(4), "grid 8x8": grid(2),
            "full 16x16": features.reshape(n, -1)}


def probed_rows(a, index, targets, all_demos, o):
    """The rows to probe and the target (cos kθ, sin kθ) of each; exits naming what is wrong."""
    key = os.path.basename(a.demos)
    by_name = {f"{key}/demo_{i}": d for i, d in enumerate(all_demos)}
    episodes, frames = targets[:, EPISODE].astype(int), targets[:, FRAME].astype(int)
    rows = np.arange(len(episodes))
    if a.frames == "first":
        first = {e: frames[episodes == e].min() for e in np.unique(episodes)}
        rows = rows[frames == np.array([first[e] for e in episodes])]
    yaws, turned, places = [], [], []
    for e, t in zip(episodes[rows], frames[rows]):
        name = index["episodes"][e]
        if name not in by_name:
            raise SystemExit(f"{a.cache}: episode {name} is not in {a.demos}")
        d = by_name[name]
        turned.append(abs(yaw_between(rotation_of_axis_angle(d["ee_ori"][0])[:, 1],
                                      rotation_of_axis_angle(d["ee_ori"][t])[:, 1])))
        yaws.append(yaw_of(d["poses"][t, o, 3:], a.symmetry))
        places.append(d["poses"][t, o, :2])
    if a.frames == "first" and max(turned) >= 2:
        raise SystemExit(f"{a.cache}: {sum(t >= 2 for t in turned)} demos' earliest cached frame shows the hand already "
                         f"turned (up to {max(turned):.0f}°): cache from the demos' start (g2p features --lookback 200)")
    if len(np.unique(episodes[rows])) < a.folds:
        raise SystemExit(f"{a.cache}: {len(np.unique(episodes[rows]))} demos, fewer than --folds {a.folds}")
    if a.target == "position":
        return rows, np.array(places, dtype=np.float64)
    return rows, np.stack([np.cos(yaws), np.sin(yaws)], 1)


def report(name, dims, errors, target):
    if target == "position":
        print(f"  {name:11s} {dims:>6} dims: position error median {np.median(errors):5.1f} mm, "
              f"under 10 mm {100 * np.mean(errors < 10):3.0f} %")
        return
    print(f"  {name:11s} {dims:>6} dims: yaw error median {np.median(errors):5.1f}°, "
          f"under 10° {100 * np.mean(errors < 10):3.0f} %")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cache")
    p.add_argument("demos")
    p.add_argument("--object", type=int, default=None)
    p.add_argument("--symmetry", type=int, default=2)
    p.add_argument("--folds", type=int, default=5)
    p.add_argument("--frames", choices=["first", "all"], default="first")
    p.add_argument("--target", choices=["yaw", "position"], default="yaw")
    a = p.parse_args()
    index, features, targets = load_cache(a.cache)
    all_demos = list(demos(a.demos))
    o = nearest_object(all_demos) if a.object is None else a.object
    rows, y = probed_rows(a, index, targets, all_demos, o)
    episodes = targets[rows, EPISODE].astype(int)
    print(f"{a.cache} ({index['backbone']}): object {o}, {len(y)} frames of {len(np.unique(episodes))} demos, "
          f"{a.folds}-fold by demo, " + (f"yaw symmetry {a.symmetry}, " if a.target == "yaw" else "position (x, y), ")
          + ("each demo's first frame" if a.frames == "first" else "every cached frame"))
    k = 0 if a.target == "position" else a.symmetry
    for name, x in poolings(features[rows]).items():
        report(name, x.shape[1], cross_validated_error(x, y, episodes, a.folds, k), a.target)
    report("constant", 0, constant_error(y, episodes, a.folds, k), a.target)


if __name__ == "__main__":
    main()
