#!/usr/bin/python3
"""scripts/subgoal_oracle.py finds a displacement that the frame decides, and finds none where
there is none: its "nothing beats the mean" on gameplay (docs/affordance.md) is a measurement only if the
same oracle, on files of the same layout, beats the mean where the frame holds the answer.

Synthetic recordings and labels (the fields the script reads, g2p.recording/1 and
g2p.labels/1 names): three play seeds, 150 grasps each. "decided": the palm carries the grasped
object to the next object of the list (the cup to the plate, …), lifted 13 cm; "noise": it moves
at random. And malformed labels and recordings are refused naming the file and the field. Exits 1
naming the case that failed."""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "subgoal_oracle.py")
OBJECTS, FRAMES, GRASPS = 4, 120, 150


def quaternion_rotation(q):  # written here, not imported from the scripts: the data must not share their convention
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def write_case(folder, decided, rng):
    names, grasp = [], {k: [] for k in ("recording", "hand", "t_c", "t_r", "t_r_kp", "object", "palm_c", "palm_kp",
                                        "subgoal")}
    for rec, seed in enumerate((1, 2, 3)):
        name = f"kitchen_s{seed}_p00.h5"
        names.append(name)
        poses = np.zeros((FRAMES, OBJECTS, 7), np.float32)
        poses[:, :, :3] = rng.uniform(-0.5, 0.5, (FRAMES, OBJECTS, 3))
        poses[:, :, 3] = 1.0
        with h5py.File(os.path.join(folder, name), "w") as r:
            r.attrs["scene"], r.attrs["seed"] = "galley", seed
            r["objects/names"] = np.array([b"cup", b"plate", b"bowl", b"jug"])
            r["objects/poses"] = poses
            r["objects/fill"] = np.full((FRAMES, OBJECTS), np.nan, np.float32)
            r["camera/T_wc"] = np.tile(np.eye(4), (FRAMES, 1, 1))
            r["game/en"] = np.array([b"Put the cup on the plate."], dtype=h5py.string_dtype())
            r["game/frame"] = np.array([0], np.uint32)
            r["game/kind"] = np.array([0], np.uint8)
        for _ in range(GRASPS):
            t_c, obj = int(rng.integers(0, FRAMES - 30)), int(rng.integers(0, OBJECTS))
            q = rng.normal(size=4)
            q /= np.linalg.norm(q)
            p_c = rng.uniform(-0.5, 0.5, 3)
            destination = poses[t_c, (obj + 1) % OBJECTS, :3]
            move = (destination - p_c + [0, 0, 0.13]) if decided else rng.normal(0, 0.15, 3)
            R = quaternion_rotation(q)
            for key, value in (("recording", rec), ("hand", 1), ("t_c", t_c), ("t_r", t_c + 25), ("t_r_kp", t_c + 20),
                               ("object", obj), ("palm_c", np.concatenate([p_c, q])),
                               ("palm_kp", np.concatenate([p_c + move, q])),
                               ("subgoal", np.concatenate([R.T @ move, [1, 0, 0, 0, 1, 0]]))):
                grasp[key].append(value)
    labels = os.path.join(folder, "labels.h5")
    with h5py.File(labels, "w") as f:
        f["recordings"] = np.array([n.encode() for n in names])
        types = {"recording": np.uint32, "hand": np.uint8, "t_c": np.uint32, "t_r": np.uint32, "t_r_kp": np.uint32,
                 "object": np.int32, "palm_c": np.float64, "palm_kp": np.float64, "subgoal": np.float32}
        for key, values in grasp.items():
            f["grasps/" + key] = np.array(values, types[key])
    return labels


def run(labels, folder):
    return subprocess.run([sys.executable, SCRIPT, labels, folder, "--json"], capture_output=True, text=True)


def bad_inputs(rng):
    """Malformed inputs exit non-zero naming the file and what is missing, never a traceback."""
    failures = []
    with tempfile.TemporaryDirectory() as folder:
        labels = write_case(folder, True, rng)
        recording = os.path.join(folder, "kitchen_s2_p00.h5")
        cases = []
        with h5py.File(labels, "a") as f:
            del f["grasps/palm_kp"]
        cases.append(("a labels file without grasps/palm_kp", labels,
                      ["labels.h5", "'grasps/palm_kp'", "g2p.labels/1"]))
        not_hdf5 = os.path.join(folder, "not.h5")
        with open(not_hdf5, "w") as f:
            f.write("not HDF5")
        cases.append(("a labels file that is not HDF5", not_hdf5, ["not.h5", "not a readable HDF5 file"]))
        for name, path, expected in cases:
            out = run(path, folder)
            if out.returncode == 0 or "Traceback" in out.stderr or not all(e in out.stderr for e in expected):
                failures.append(f"{name}: exit {out.returncode}, stderr {out.stderr!r}; expected {expected}")
        labels = write_case(folder, True, rng)
        with h5py.File(recording, "a") as r:
            del r["objects/poses"]
        out = run(labels, folder)
        expected = ["kitchen_s2_p00.h5", "'objects/poses'", "g2p.recording/1"]
        if out.returncode == 0 or "Traceback" in out.stderr or not all(e in out.stderr for e in expected):
            failures.append(f"a recording without objects/poses: exit {out.returncode}, stderr {out.stderr!r}")
    return failures


def oracle(labels, folder):
    out = run(labels, folder)
    if out.returncode != 0:
        sys.exit(f"subgoal_oracle.py failed: {out.stderr}")
    return json.loads(out.stdout)


def main():
    rng = np.random.default_rng(0)
    failures = []
    for case, decided in (("decided", True), ("noise", False)):
        with tempfile.TemporaryDirectory() as folder:
            r = oracle(write_case(folder, decided, rng), folder)
        mean, frame = r["world/mean"]["error_mm"], r["world/frame"]["error_mm"]
        print(f"{case}: {r['grasps']} grasps, world frame: mean {mean:.1f} mm, frame oracle {frame:.1f} mm")
        if decided and not frame < 0.25 * mean:
            failures.append(f"decided: the frame oracle ({frame:.1f} mm) should be far below the mean ({mean:.1f} mm)")
        if not decided and not frame > 0.9 * mean:
            failures.append(f"noise: the frame oracle ({frame:.1f} mm) beat the mean ({mean:.1f} mm) on noise")
    failures += bad_inputs(rng)
    if failures:
        sys.exit("\n".join(failures))
    print("bad inputs: each named by its file and field")


if __name__ == "__main__":
    main()
