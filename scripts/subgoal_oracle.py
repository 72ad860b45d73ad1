#!/usr/bin/python3
"""Is the sub-goal displacement predictable from one frame? Oracle regressors on privileged state.

The sub-goal head predicts Eq. 2's δ (the palm's displacement from the contact t_c to the
release keypoint t_r^kp, in the palm's frame at t_c) from one frame's backbone features. Its
error barely beats the training mean (docs/affordance.md). This script asks whether
any regressor could do better from what one frame shows, by giving the frame's content exactly,
as the simulator knows it, at the contact itself (the best frame of the head's 1.5 s look-back):

  mean         the training folds' mean δ (what a head that learned nothing but the bias gives)
  frame        everything one frame shows, given exactly: the grasped object's kind, the hand
               (left/right), the palm's pose, every object's position in the palm's frame and
               fill level, the head camera's pose, the kitchen layout (and layout × kind, and kind × each
               object's offset from the palm, so a fit can head for an object the kind implies) — by
               ridge regression and by k nearest neighbours (standardised features), which of them
               and its setting chosen inside each training fold
  prompt       the frame oracle plus what the game's subtask prompt says at t_c ("Put the cup on
               the plate.": the verb, the destination word, the destination's position when it is
               an object of the world; with the layout, where a fixture such as the sink is) —
               what an instruction carries and a frame need not

Folds leave one play seed out (no session of a seed on both sides); ridge strengths and k are
chosen inside each training fold. Errors are mean Euclidean position errors of δ in mm, with a
95 % bootstrap interval over grasps, for δ as the head predicts it (in the palm's frame at t_c)
and for the same move in the world's frame (the same error for the same prediction, as R_c is a
rotation; but a constant is another predictor in each frame: "up" in the world is a different
vector in every palm's frame).

usage: subgoal_oracle.py LABELS.h5 RECORDINGS_DIR [RECORDINGS_DIR ...] [--json]
  (the labels of `g2p extract`, and the folders holding the recordings it names)
"""
import argparse
import json
import os
import sys

import h5py
import numpy as np

from grasp_at_close import rotation_of_quaternion

LAMBDAS = [1e-2, 1, 10, 100, 1e3, 1e4, 1e5]
NEIGHBOURS = [1, 3, 5, 10, 20]


def opened(path, what):
    """An HDF5 file, or an exit naming it and what it should have been."""
    try:
        return h5py.File(path, "r")
    except OSError as e:
        sys.exit(f"subgoal_oracle: {path}: not a readable HDF5 file ({e}); expected {what}")


def field(f, key, what):
    """f[key] read whole, or an exit naming the file, the field and what was expected."""
    if key not in f:
        sys.exit(f"subgoal_oracle: {f.filename}: no field '{key}' (expected {what})")
    return f[key][()]


def attribute(f, key, what):
    if key not in f.attrs:
        sys.exit(f"subgoal_oracle: {f.filename}: no attribute '{key}' (expected {what})")
    return f.attrs[key]


LABELS = "labels of g2p extract, g2p.labels/1"
RECORDING = "a play recording of g2p play, g2p.recording/1"


def find_recording(name, dirs):
    for d in dirs:
        path = os.path.join(d, name)
        if os.path.exists(path):
            return path
    sys.exit(f"subgoal_oracle: recording {name} (named by the labels) is in none of {dirs}")


def prompts_of(r):
    """The game's subtask prompts as (first frame, verb, destination): "Put the cup on the
    plate." → (frame, "put", "plate")."""
    out = []
    for text, at, kind in zip(*(field(r, k, RECORDING) for k in ("game/en", "game/frame", "game/kind"))):
        words = (text.decode() if isinstance(text, bytes) else str(text)).rstrip(".").lower().split()
        if kind == 0 and words:
            out.append((int(at), words[0], words[-1]))
    return out


def prompt_at(prompts, frame):
    shown = [(verb, dest) for at, verb, dest in prompts if at <= frame]
    return shown[-1] if shown else ("", "")


def one_hot(values):
    names = sorted(set(values))
    return np.array([[float(v == n) for n in names] for v in values])


def interactions(a, b):
    return np.einsum("ni,nj->nij", a, b).reshape(len(a), -1)


def grasp_rows(labels_path, dirs):
    """Per grasp: frame features, prompt features, the targets (δ's position, in the palm's frame
    at t_c as the head predicts it, and the same move in the world's frame) and the play seed."""
    with opened(labels_path, LABELS) as f:
        names = [n.decode() if isinstance(n, bytes) else str(n) for n in field(f, "recordings", LABELS)]
        g = {k: field(f, "grasps/" + k, LABELS)
             for k in ("recording", "hand", "t_c", "object", "palm_c", "palm_kp", "subgoal")}
    files, frame, positions, layout, kind, verb, dest, dest_pos, y_palm, y_world, seeds = {}, *([] for _ in range(10))
    for i in range(len(g["t_c"])):
        rec = int(g["recording"][i])
        if rec not in files:  # a recording's names, prompts, layout and seed read once
            if rec >= len(names):
                sys.exit(f"subgoal_oracle: {labels_path}: grasp {i} names recording {rec}, "
                         f"but 'recordings' lists {len(names)}")
            h = opened(find_recording(names[rec], dirs), RECORDING)
            files[rec] = (h, [n.decode() if isinstance(n, bytes) else str(n) for n in field(h, "objects/names", RECORDING)],
                          prompts_of(h), str(attribute(h, "scene", RECORDING)), int(attribute(h, "seed", RECORDING)),
                          field(h, "objects/poses", RECORDING), field(h, "objects/fill", RECORDING),
                          field(h, "camera/T_wc", RECORDING))
        r, objects, prompts, scene, seed, poses, fill, camera = files[rec]
        t_c, obj = int(g["t_c"][i]), int(g["object"][i])
        if t_c >= len(poses):
            sys.exit(f"subgoal_oracle: {labels_path}: grasp {i} has t_c {t_c}, past the {len(poses)} frames of "
                     f"{names[rec]}")
        world = poses[t_c][:, :3].astype(np.float64)
        p_c, R_c = g["palm_c"][i][:3], rotation_of_quaternion(g["palm_c"][i][3:])
        frame.append(np.concatenate([[g["hand"][i]], p_c, R_c.ravel(), world.ravel(), ((world - p_c) @ R_c).ravel(),
                                     np.nan_to_num(fill[t_c]), camera[t_c][:3].ravel()]))
        positions.append(np.concatenate([(world - p_c).ravel(), ((world - p_c) @ R_c).ravel()]))
        layout.append(scene)
        kind.append(objects[obj] if obj >= 0 else "unknown")
        v, d = prompt_at(prompts, t_c)
        verb.append(v)
        dest.append(d)
        # A destination that is an object of the world: where it stands (the nearest of its kind).
        same = [j for j, n in enumerate(objects) if n == d or n.endswith("_" + d)]
        nearest = min(same, key=lambda j: np.linalg.norm(world[j] - p_c)) if same else None
        dest_pos.append(world[nearest] - p_c if nearest is not None else np.zeros(3))
        moved = g["palm_kp"][i][:3] - p_c
        assert np.allclose(R_c.T @ moved, g["subgoal"][i][:3], atol=1e-4), "δ is the palm's move in its own frame"
        y_palm.append(g["subgoal"][i][:3].astype(np.float64))
        y_world.append(moved)
        seeds.append(seed)
    for f in files.values():
        f[0].close()
    L, K, V, D = one_hot(layout), one_hot(kind), one_hot(verb), one_hot(dest)
    # The grasped kind × every object's offset from the palm: where "the plate, if a cup is held"
    # is, so a linear fit can go to an object the kind implies.
    frame = np.hstack([np.array(frame), L, K, interactions(L, K), interactions(K, np.array(positions))])
    prompt = np.hstack([frame, V, D, interactions(L, D), interactions(V, K), np.array(dest_pos)])
    return frame, prompt, {"palm": np.array(y_palm), "world": np.array(y_world)}, np.array(seeds)


def standardise(train, test):
    mean, std = train.mean(0), train.std(0)
    std[std < 1e-9] = 1.0
    return (train - mean) / std, (test - mean) / std


def ridge(train_x, train_y, test_x, lambdas):
    """Predictions for every ridge strength, from one SVD of the standardised, centred features
    (the intercept, the training mean, is not shrunk)."""
    x, t = standardise(train_x, test_x)
    centre = train_y.mean(0)
    u, sv, vt = np.linalg.svd(x, full_matrices=False)
    uy = u.T @ (train_y - centre)
    return [t @ (vt.T @ ((sv / (sv * sv + lam))[:, None] * uy)) + centre for lam in lambdas]


def neighbours(train_x, train_y, test_x, ks):
    """Predictions for every k: the mean target of the k nearest training rows."""
    x, t = standardise(train_x, test_x)
    d = (t * t).sum(1)[:, None] + (x * x).sum(1)[None, :] - 2.0 * t @ x.T  # squared distances
    order = np.argsort(d, axis=1)
    return [train_y[order[:, :k]].mean(1) for k in ks]


def ridge_or_neighbours(train_x, train_y, test_x, settings):
    """Settings ("ridge", λ) and ("neighbours", k) in one list, so the inner folds choose the
    regressor as well as its strength: no choice is made on the rows it is scored on."""
    out = {}
    for kind, fit in (("ridge", ridge), ("neighbours", neighbours)):
        mine = [v for k, v in settings if k == kind]
        if mine:
            out.update({(kind, v): p for v, p in zip(mine, fit(train_x, train_y, test_x, mine))})
    return [out[s] for s in settings]


REGRESSORS = [("ridge", lam) for lam in LAMBDAS] + [("neighbours", k) for k in NEIGHBOURS]


def mean_of(train_x, train_y, test_x, settings):
    return [np.repeat(train_y.mean(0, keepdims=True), len(test_x), axis=0) for _ in settings]


def errors(y, prediction):
    return np.linalg.norm(y - prediction, axis=1) * 1000.0  # mm


def inner_choice(x, y, groups, fit, settings):
    """The setting with the least error over leave-one-group-out folds inside the training set."""
    total = np.zeros(len(settings))
    for g in np.unique(groups):
        inside, out = groups != g, groups == g
        total += [errors(y[out], p).sum() for p in fit(x[inside], y[inside], x[out], settings)]
    return settings[int(np.argmin(total))]


def cross_validated(x, y, groups, fit, settings):
    """Leave one play seed out; the setting chosen inside each training fold."""
    prediction = np.zeros_like(y)
    for g in np.unique(groups):
        inside, out = groups != g, groups == g
        s = inner_choice(x[inside], y[inside], groups[inside], fit, settings)
        prediction[out] = fit(x[inside], y[inside], x[out], [s])[0]
    return errors(y, prediction)


def interval(e, rng, draws=2000):
    means = [e[rng.integers(0, len(e), len(e))].mean() for _ in range(draws)]
    return float(np.percentile(means, 2.5)), float(np.percentile(means, 97.5))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("labels")
    parser.add_argument("recordings", nargs="+")
    parser.add_argument("--json", action="store_true")
    a = parser.parse_args()
    frame, prompt, targets, seeds = grasp_rows(a.labels, a.recordings)
    if len(np.unique(seeds)) < 3:
        sys.exit("subgoal_oracle: needs recordings of at least 3 play seeds (folds leave one seed out)")
    rng = np.random.default_rng(0)
    results = {"grasps": int(len(seeds)), "play_seeds": int(len(np.unique(seeds))),
               "mean_displacement_mm": float(np.linalg.norm(targets["world"], axis=1).mean() * 1000)}
    candidates = {
        "mean": (frame, mean_of, [None]),
        "frame": (frame, ridge_or_neighbours, REGRESSORS),
        "prompt": (prompt, ridge_or_neighbours, REGRESSORS),
    }
    for target, y in targets.items():
        for name, (x, fit, settings) in candidates.items():
            e = cross_validated(x, y, seeds, fit, settings)
            lo, hi = interval(e, rng)
            results[f"{target}/{name}"] = {"error_mm": float(e.mean()), "interval_mm": [lo, hi]}
    if a.json:
        print(json.dumps(results, indent=1))
        return
    print(f"{results['grasps']} grasps of {results['play_seeds']} play seeds; "
          f"mean |δ| {results['mean_displacement_mm']:.1f} mm; position error of δ, mm [95 %]:")
    print(f"  {'':8s} {'palm frame (as the head predicts δ)':>36s} {'world frame':>24s}")
    for name in candidates:
        cells = [results[f"{t}/{name}"] for t in targets]
        print(f"  {name:8s}" + "".join(f"{c['error_mm']:>20.1f} [{c['interval_mm'][0]:.1f}, {c['interval_mm'][1]:.1f}]"
                                      for c in cells))


if __name__ == "__main__":
    main()
