#!/usr/bin/python3
"""Opens a g2p demos file with h5py as a robomimic/LIBERO reader would and checks the layout:
N demos, all ending in success, shapes and ranges of every stream, the affordance truth."""
import json
import sys

import h5py
import numpy as np

path, want = sys.argv[1], int(sys.argv[2])
with h5py.File(path, "r") as f:
    data = f["data"]
    args = json.loads(data.attrs["env_args"])
    assert args["controller"]["type"] == "OSC_POSE", args
    demos = sorted(data.keys(), key=lambda k: int(k.split("_")[1]))
    assert len(demos) == want, (len(demos), want)
    total = 0
    for name in demos:
        d = data[name]
        t = int(d.attrs["num_samples"])
        total += t
        a = d["actions"][()]
        assert a.shape == (t, 7) and np.all(np.abs(a) <= 1), a.shape
        assert set(np.unique(a[:, 6])) <= {-1.0, 1.0}, np.unique(a[:, 6])
        assert d["rewards"].shape == (t,) and d["dones"].shape == (t,)
        assert d["dones"][-1] == 1 and d["rewards"][-1] == 1, "a demo that does not end in success"
        assert d["states"].shape[0] == t
        for key, shape in [("agentview_rgb", (t, 128, 128, 3)), ("eye_in_hand_rgb", (t, 128, 128, 3)),
                           ("ee_pos", (t, 3)), ("ee_ori", (t, 3)), ("gripper_states", (t, 2)),
                           ("joint_states", (t, 7))]:
            assert d["obs"][key].shape == shape, (key, d["obs"][key].shape)
        assert d["obs"]["agentview_rgb"].dtype == np.uint8
        assert d["obs"]["agentview_rgb"][()].std() > 5, "a blank image"
        g = d["affordance"]
        assert len(g["frame"]) >= 1 and np.all(g["frame"][()] < t)
        uv = g["uv"][()]
        assert np.all((uv >= 0) & (uv < 128)) or not np.all(g["valid"][()]), uv
    assert int(data.attrs["total"]) == total
print(f"{path}: {want} demos, {total} steps, layout ok")
