#!/usr/bin/env python3
"""Independent recomputation of Eq. 1 and Eq. 2 from a g2p.labels/1 file and its recordings,
with h5py and numpy only. Exit 0 if every sub-goal agrees to 1e-4, every valid projection to
0.05 px, and the validity mask is exactly z > 0 and in the image.
Usage: check_labels.py LABELS.h5 RECORDINGS_DIR
"""
import os
import sys

import h5py
import numpy as np


def rotation(q):  # wxyz → R
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def main(labels_path, rec_dir):
    L = h5py.File(labels_path, "r")
    assert L.attrs["schema"] in ("g2p.labels/1", b"g2p.labels/1")
    H_r = float(L.attrs["H_r_s"])
    names = [n.decode() if isinstance(n, bytes) else n for n in L["recordings"][()]]
    recs = [h5py.File(os.path.join(rec_dir, n), "r") for n in names]
    g = {k: L["grasps/" + k][()] for k in ("recording", "hand", "t_c", "t_r", "t_r_kp", "palm_c", "palm_kp", "subgoal")}
    worst_sg = worst_px = 0.0
    for i in range(len(g["t_c"])):
        r = recs[g["recording"][i]]
        side = "left" if g["hand"][i] == 0 else "right"
        pc, pk = g["palm_c"][i], g["palm_kp"][i]  # the poses Eq. 2 used (tracked or Ceres-refined)
        Rc, Rk = rotation(pc[3:]), rotation(pk[3:])
        rel = Rc.T @ Rk
        delta = np.concatenate([Rc.T @ (pk[:3] - pc[:3]), rel[:, 0], rel[:, 1]])  # ρ: first two columns
        worst_sg = max(worst_sg, float(np.abs(delta - g["subgoal"][i]).max()))
    f = {k: L["frames/" + k][()] for k in ("recording", "frame", "grasp", "uv", "valid")}
    fps = 30.0
    for j in range(len(f["frame"])):
        gi = f["grasp"][j]
        r = recs[f["recording"][j]]
        t = int(f["frame"][j])
        side = "left" if g["hand"][gi] == 0 else "right"
        tc = int(g["t_c"][gi])
        assert tc - round(H_r * fps) <= t <= int(g["t_r"][gi]), "frame outside [t_c − H_r, t_r]"
        if t > tc and not r[f"hands/{side}/tracked"][t]:
            assert f["valid"][j] == 0, "an untracked frame after t_c must be masked"
            continue
        # τ(t): the contact position p_tc (as stored) on the lookback, the current palm after t_c
        p = g["palm_c"][gi][:3] if t <= tc else r[f"hands/{side}/joints"][t, 0, :3].astype(np.float64)
        K, T = r["camera/K"][()], r["camera/T_wc"][t]
        c = T[:3, :3] @ p + T[:3, 3]
        u, v = K[0, 0] * c[0] / c[2] + K[0, 2], K[1, 1] * c[1] / c[2] + K[1, 2]
        W, H = r["camera/K"].attrs["width"], r["camera/K"].attrs["height"]
        inside = c[2] > 0 and 0 <= u < W and 0 <= v < H
        assert bool(f["valid"][j]) == bool(inside), f"validity mask wrong at frame {t}"
        if inside:
            worst_px = max(worst_px, float(np.hypot(u - f["uv"][j, 0], v - f["uv"][j, 1])))
    print(f"{len(g['t_c'])} grasps, {len(f['frame'])} frames: worst sub-goal error {worst_sg:.2e}, worst projection {worst_px:.4f} px")
    return worst_sg <= 1e-4 and worst_px <= 0.05


if __name__ == "__main__":
    sys.exit(0 if main(sys.argv[1], sys.argv[2]) else 1)
