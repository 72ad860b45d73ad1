#!/usr/bin/python3
"""The onnx backbone on a tiny model built here (python3-onnx): an 8×8-stride-8 convolution, as a
ViT's patch embedding, exported once with an NCHW output and once as 256 patch tokens after a
class token. `g2p features --backbone onnx:...` on a demos file must equal NumPy's computation of
the same convolution on the same frames and normalisation. Usage: check_onnx_backbone.py G2P TMP"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

g2p, tmp = sys.argv[1], sys.argv[2]
rng = np.random.default_rng(0)
W = rng.normal(size=(8, 3, 8, 8)).astype(np.float32) * 0.1
B = rng.normal(size=(8,)).astype(np.float32)


def model(path, tokens):
    nodes = [helper.make_node("Conv", ["image", "W", "B"], ["conv"], kernel_shape=[8, 8], strides=[8, 8])]
    inits = [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")]
    out = "conv"
    if tokens:  # [1,8,16,16] → [1,256,8], then a class token in front → [1,257,8]
        inits += [numpy_helper.from_array(np.array([1, 8, 256], np.int64), "shape"),
                  numpy_helper.from_array(np.full((1, 1, 8), 7.0, np.float32), "cls")]
        nodes += [helper.make_node("Reshape", ["conv", "shape"], ["flat"]),
                  helper.make_node("Transpose", ["flat"], ["tok"], perm=[0, 2, 1]),
                  helper.make_node("Concat", ["cls", "tok"], ["tokens"], axis=1)]
        out = "tokens"
    shape = [1, 257, 8] if tokens else [1, 8, 16, 16]
    g = helper.make_graph(nodes, "tiny", [helper.make_tensor_value_info("image", TensorProto.FLOAT, [1, 3, 128, 128])],
                          [helper.make_tensor_value_info(out, TensorProto.FLOAT, shape)], inits)
    onnx.save(helper.make_model(g, opset_imports=[helper.make_opsetid("", 13)]), path)


demos = os.path.join(tmp, "onnx_demos.h5")
subprocess.run([g2p, "demos", "--task", "pick_place", "--num", "1", "--seed", "4", "--out", demos], check=True,
               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
mean, std = np.array([10.0, 20.0, 30.0]), np.array([50.0, 60.0, 70.0])
with h5py.File(demos, "r") as f:
    frames = f["data/demo_0/obs/agentview_rgb"][()]
for layout in ("nchw", "tokens"):
    path = os.path.join(tmp, f"tiny_{layout}.onnx")
    model(path, layout == "tokens")
    cache = os.path.join(tmp, f"cache_{layout}")
    subprocess.run([g2p, "features", "--backbone", "onnx:" + path, "--onnx-size", "128", "--onnx-layout", layout,
                    "--onnx-mean", *map(str, mean), "--onnx-std", *map(str, std), "--demos", demos, "--out", cache],
                   check=True, stdout=subprocess.DEVNULL)
    index = json.load(open(os.path.join(cache, "index.json")))
    assert index["channels"] == 8, index
    feats = np.load(os.path.join(cache, index["shards"][0]["features"]))
    targets = np.load(os.path.join(cache, index["shards"][0]["targets"]))
    worst = 0.0
    for row in range(feats.shape[0]):
        x = (frames[int(targets[row, 14])].astype(np.float64) - mean) / std  # H, W, 3
        patches = x.reshape(16, 8, 16, 8, 3)  # gy, py, gx, px, c
        want = np.einsum("ycxdk,okcd->oyx", patches.transpose(0, 1, 2, 3, 4), W.astype(np.float64)) + B[:, None, None]
        worst = max(worst, float(np.max(np.abs(feats[row] - want))))
    print(f"{layout}: {feats.shape[0]} frames, max abs error {worst:.2e}")
    assert worst < 1e-3, worst
