#!/usr/bin/env python3
"""Datasets across the robomimic / LIBERO boundary, read by their own rules with Debian's h5py.

1. A demos file `g2p demos` wrote, read the way robomimic's and LIBERO's loaders read it; each
   check cites the line it follows: robomimic at d309eae (robomimic/utils/dataset.py,
   file_utils.py, env_utils.py, train_utils.py) and LIBERO at its master
   (libero/libero/utils/dataset_utils.py, scripts/create_dataset.py).
2. A dataset in LIBERO's published layout (scripts/create_dataset.py's groups, datasets and
   attributes), written here with h5py and never by g2p, trained on with `g2p train` and the
   policy evaluated in the replica of its task with `g2p eval`.

Usage: dataset_interop_test.py G2P
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

G2P = sys.argv[1]
results = {"passed": 0, "failed": 0}


def check(name, cond, detail=""):
    results["passed" if cond else "failed"] += 1
    print(("ok   " if cond else "FAIL ") + name + ("" if cond else f": {detail}"))


def run(*args):
    p = subprocess.run([G2P, "--threads", "2", *args], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


OBS_KEYS = ["agentview_rgb", "eye_in_hand_rgb", "ee_pos", "ee_ori", "ee_states", "gripper_states", "joint_states"]


def read_like_robomimic_and_libero(path):
    with h5py.File(path, "r") as f:
        # robomimic dataset.py:199 — filter keys: demo names as bytes, decoded.
        masks = {k: [e.decode("utf-8") for e in np.array(f[f"mask/{k}"][:])] for k in ("train", "valid")}
        demos = sorted(f["data"].keys(), key=lambda d: int(d[5:]))  # LIBERO dataset_utils.py:30
        check("mask/train and mask/valid (train_utils.py's validation) split every demo once",
              sorted(masks["train"] + masks["valid"], key=lambda d: int(d[5:])) == demos, masks)
        for ep in demos:
            g = f[f"data/{ep}"]
            n = int(g.attrs["num_samples"])  # dataset.py:221
            shapes_ok = all(g[f"obs/{k}"].shape[0] == n for k in OBS_KEYS)
            # dataset.py:322 — next_obs/KEY for every obs key it loads (hdf5_load_next_obs = True).
            next_ok = all(g[f"next_obs/{k}"].shape == g[f"obs/{k}"].shape for k in OBS_KEYS)
            step_ok = np.array_equal(g["next_obs/ee_pos"][:-1], g["obs/ee_pos"][1:])
            ee_ok = g["obs/ee_states"].shape == (n, 6)  # LIBERO create_dataset.py:244, read with data.use_ee
            arrays_ok = g["actions"].shape == (n, 7) and g["rewards"].shape == (n,) and g["dones"].shape == (n,)
            check(f"{ep}: obs, next_obs one step on, ee_states, actions/rewards/dones",
                  shapes_ok and next_ok and step_ok and ee_ok and arrays_ok)
        env_meta = json.loads(f["data"].attrs["env_args"])  # file_utils.py:110
        check("env_args has env_kwargs (file_utils.py:111) and type (env_utils.py:68), not robosuite's",
              isinstance(env_meta["env_kwargs"], dict) and env_meta["type"] not in (1, 2, 3), env_meta)
        check("env_args' cameras name the obs streams (KEY_rgb)",
              all(f"obs/{c}_rgb" in f[f"data/{demos[0]}"] for c in env_meta["cameras"]), env_meta["cameras"])
        problem_info = json.loads(f["data"].attrs["problem_info"])  # LIBERO dataset_utils.py:43-45
        check("problem_info's language_instruction", problem_info["language_instruction"] == "put the bowl on the plate",
              problem_info)
        attrs = f["data"].attrs
        # LIBERO scripts/check_dataset_integrity.py:28 reads attrs["tag"] ("libero-v1" on LIBERO's own).
        check("LIBERO's data attributes: num_demos, total, macros_image_convention, a tag that is ours",
              int(attrs["num_demos"]) == len(demos) and attrs["macros_image_convention"] == "opencv"
              and attrs["tag"] == "g2p.demos/2"
              and int(attrs["total"]) == sum(int(f[f"data/{d}"].attrs["num_samples"]) for d in demos))


def write_libero_layout(path, instruction, bddl, demos=3, steps=40, with_problem_info=True):
    """A file as LIBERO's scripts/create_dataset.py lays it out (lines 79-118 and 236-271)."""
    rng = np.random.default_rng(0)
    with h5py.File(path, "w") as f:
        grp = f.create_group("data")
        grp.attrs["env_name"] = "Libero_Kitchen_Tabletop_Manipulation"
        if with_problem_info:
            grp.attrs["problem_info"] = json.dumps({"problem_name": "libero_kitchen_tabletop_manipulation",
                                                    "domain_name": "robosuite",
                                                    "language_instruction": instruction})
        grp.attrs["macros_image_convention"] = "opengl"
        grp.attrs["bddl_file_name"] = bddl
        grp.attrs["bddl_file_content"] = "(define (problem LIBERO_Kitchen_Tabletop_Manipulation))"
        grp.attrs["env_args"] = json.dumps({"type": 1, "env_name": "Libero_Kitchen_Tabletop_Manipulation",
                                            "problem_name": "libero_kitchen_tabletop_manipulation",
                                            "bddl_file": bddl, "env_kwargs": {"control_freq": 20}})
        for i in range(demos):
            ep = grp.create_group(f"demo_{i}")
            obs = ep.create_group("obs")
            ee = np.concatenate([0.1 * rng.standard_normal((steps, 3)), np.tile([3.1, 0.0, 0.0], (steps, 1))], 1)
            obs.create_dataset("gripper_states", data=np.tile([0.04, -0.04], (steps, 1)))
            obs.create_dataset("joint_states", data=0.1 * rng.standard_normal((steps, 7)))
            obs.create_dataset("ee_states", data=ee)
            obs.create_dataset("ee_pos", data=ee[:, :3])
            obs.create_dataset("ee_ori", data=ee[:, 3:])
            for cam in ("agentview_rgb", "eye_in_hand_rgb"):
                obs.create_dataset(cam, data=rng.integers(0, 256, (steps, 128, 128, 3), dtype=np.uint8))
            actions = np.clip(0.3 * rng.standard_normal((steps, 7)), -1, 1)
            actions[:, 6] = np.where(np.arange(steps) < steps // 2, -1.0, 1.0)
            ep.create_dataset("actions", data=actions)
            ep.create_dataset("states", data=rng.standard_normal((steps, 45)))
            ep.create_dataset("robot_states", data=rng.standard_normal((steps, 9)))
            rewards = np.zeros(steps, dtype=np.uint8)
            rewards[-1] = 1
            ep.create_dataset("rewards", data=rewards)
            ep.create_dataset("dones", data=rewards.copy())
            ep.attrs["num_samples"] = steps
            ep.attrs["model_file"] = "<mujoco model='libero'/>"
            ep.attrs["init_state"] = np.zeros(45)
        grp.attrs["num_demos"] = demos
        grp.attrs["total"] = demos * steps


def main():
    tmp = tempfile.mkdtemp(prefix="g2p_interop_")
    g2p_file = os.path.join(tmp, "g2p.h5")
    rc, out = run("demos", "--task", "bowl_on_plate", "--num", "3", "--out", g2p_file)
    check("g2p demos writes a file", rc == 0, out)
    if rc == 0:
        read_like_robomimic_and_libero(g2p_file)
    small = os.path.join(tmp, "small.h5")
    rc, out = run("demos", "--task", "bowl_on_plate", "--num", "2", "--no-next-obs", "--valid-fraction", "0",
                  "--out", small)
    with h5py.File(small, "r") as f:
        check("--no-next-obs and --valid-fraction 0: no next_obs/, every demo in mask/train",
              rc == 0 and "next_obs" not in f["data/demo_0"] and len(f["mask/train"]) == 2
              and len(f["mask/valid"]) == 0, out)

    pour = os.path.join(tmp, "pour.h5")
    rc, out = run("demos", "--task", "pour", "--num", "1", "--out", pour)
    with h5py.File(pour, "r") as f:
        meta = json.loads(f["data"].attrs["env_args"])
        aff = f["data/demo_0/affordance"].attrs
        check("a robot replica's head camera: stored as agentview, named so everywhere, the sensor said",
              rc == 0 and meta["cameras"] == ["agentview", "eye_in_hand"] and meta["agentview_camera"] == "head"
              and aff["camera"] == "agentview" and aff["sensor"] == "head", (out, meta, dict(aff)))

    libero = os.path.join(tmp, "put_the_bowl_on_the_plate_demo.hdf5")
    write_libero_layout(libero, "put the bowl on the plate",
                        "libero/libero/bddl_files/libero_goal/put_the_bowl_on_the_plate.bddl")
    run_dir = os.path.join(tmp, "run")
    rc, out = run("train", "--learner", "act", "--demos", libero, "--steps", "3", "--out", run_dir)
    check("g2p train reads LIBERO's layout (uint8 rewards and dones, opengl frames, problem_info)", rc == 0, out)
    config = open(os.path.join(run_dir, "config.ini")).read() if rc == 0 else ""
    check("its instruction names the replica of that task", "task = bowl_on_plate" in config, config[:300])
    rc, out = run("eval", "--task", "bowl_on_plate", "--policy", run_dir, "--rollouts", "1", "--json")
    check("g2p eval runs the policy trained on it in the replica", rc == 0 and "success_rate" in out, out)

    drawer = os.path.join(tmp, "open_the_top_drawer_of_the_cabinet_demo.hdf5")
    write_libero_layout(drawer, "open the top drawer of the cabinet",
                        "libero/libero/bddl_files/libero_goal/open_the_top_drawer_of_the_cabinet.bddl", demos=2)
    rc, out = run("train", "--learner", "act", "--demos", drawer, "--steps", "2", "--out", os.path.join(tmp, "r2"))
    config = open(os.path.join(tmp, "r2", "config.ini")).read() if rc == 0 else ""
    check("a LIBERO task without a replica trains under its BDDL file's name",
          rc == 0 and "task = open_the_top_drawer_of_the_cabinet" in config, out + config[:300])

    bare = os.path.join(tmp, "bare.hdf5")
    write_libero_layout(bare, "", "x.bddl", demos=1, with_problem_info=False)
    rc, out = run("train", "--learner", "act", "--demos", bare, "--steps", "1", "--out", os.path.join(tmp, "r3"))
    check("a file naming neither a task nor an instruction is refused, naming both",
          rc != 0 and "env_args has no \"task\"" in out and "language_instruction" in out, out)
    shutil.rmtree(tmp)
    print(f"{results['passed']} passed, {results['failed']} failed, 0 skipped")
    sys.exit(1 if results["failed"] else 0)


main()
