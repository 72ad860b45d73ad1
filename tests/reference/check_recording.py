#!/usr/bin/env python3
"""Independent validation of g2p.recording/1 files with h5py (docs/formats.md's table), so the C++
writer is checked by code that shares nothing with it. Exit 0 if every file conforms.
Usage: check_recording.py FILE.h5 ...
"""
import sys

import h5py
import numpy as np


def check(path):
    errors = []

    def need(cond, what):
        if not cond:
            errors.append(what)

    with h5py.File(path, "r") as f:
        a = f.attrs
        for key in ("schema", "fps", "player", "recipe", "scene", "seed", "language"):
            need(key in a, f"attr {key} missing")
        need(a.get("schema") in ("g2p.recording/1", b"g2p.recording/1"), "schema is not g2p.recording/1")
        t = f["time"][()]
        T = len(t)
        need(T > 0 and np.all(np.diff(t) > 0), "/time not strictly increasing")
        if T > 1:
            need(abs(np.median(np.diff(t)) - 1.0 / float(a["fps"])) < 1e-6, "/time spacing is not 1/fps")
        need(f["camera/K"].shape == (3, 3), "/camera/K shape")
        need(f["camera/K"].attrs["width"] > 0 and f["camera/K"].attrs["height"] > 0, "/camera/K width/height")
        need(f["camera/T_wc"].shape == (T, 4, 4), "/camera/T_wc shape")
        for side in ("left", "right"):
            j = f[f"hands/{side}/joints"]
            need(j.shape == (T, 26, 7) and j.dtype == np.float32, f"/hands/{side}/joints shape/dtype")
            tracked = f[f"hands/{side}/tracked"][()].astype(bool)
            need(f[f"hands/{side}/tracked"].dtype == np.uint8, f"/hands/{side}/tracked dtype")
            q = j[()][tracked][:, :, 3:7]
            need(np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-3), f"/hands/{side} quaternions not unit")
        names = f["objects/names"][()]
        N = len(names)
        need(f["objects/poses"].shape == (T, N, 7), "/objects/poses shape")
        need(f["objects/fill"].shape == (T, N), "/objects/fill shape")
        need(len(f["objects/fill"].attrs["capacity_ml"]) == N, "capacity_ml length")
        ev = f["events"][()]
        need(set(ev.dtype.names) >= {"frame", "hand", "object", "kind"}, "/events fields")
        need(np.all(np.diff(ev["frame"].astype(np.int64)) >= 0), "/events not sorted by frame")
        need(np.all((ev["object"] >= -1) & (ev["object"] < N)), "/events object out of range")
        need(f["progress/subtask"].shape == (T,) and f["progress/subtask"].dtype == np.int16, "/progress/subtask")
        done = f["progress/done"][()]
        need(set(done.dtype.names) >= {"subtask", "frame", "predicate", "success"}, "/progress/done fields")
        if "truth" in f:
            c = f["truth/contacts"][()]
            need(c["point"].shape[1:] == (3,), "/truth/contacts point shape")
    for e in errors:
        print(f"{path}: {e}")
    return not errors


if __name__ == "__main__":
    sys.exit(0 if all(check(p) for p in sys.argv[1:]) else 1)
