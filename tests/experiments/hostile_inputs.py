#!/usr/bin/env python3
"""The hostile-input campaign: every reader of g2p, fed generated malformed files.

For each format (recordings, labels, demos, feature caches, checkpoints, NPY, experiment configs) a
valid file is made by g2p itself, then damaged many ways: truncated at many offsets, each dataset
deleted, retyped, reshaped, filled with NaN/Inf or out-of-range values, fields of JSON headers
removed or retyped, pairs of files mismatched. Each damaged file goes to the command that reads
it. A case passes when the command refuses it: exit 1 or 2 (never a signal, never 0), a message
that names the damaged file, and no output written. A damage that leaves a valid file (an optional
dataset removed, say) is listed in ACCEPTED with the reason; such a case must exit 0.

Then the reported defects' reproductions, each by name. Usage: hostile_inputs.py PATH/TO/g2p TMP_DIR
"""
import concurrent.futures
import json
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

G2P, TMP = os.path.abspath(sys.argv[1]), sys.argv[2]
counts = {"refused": 0, "accepted as valid": 0}
failures = []

# Damages that leave a valid file, by (format, dataset, damage): what the format allows.
ACCEPTED = {
    # Optional parts of a recording (docs/formats.md): the game layer, the simulator's truth, and
    # the true contacts alone (the true palms without them are still valid).
    **{("recording", d, "delete"): "optional" for d in ("game", "truth", "truth/contacts")},
    # Event tables of any length are valid: one row fewer is another valid table.
    **{("recording", d, "shorten"): "a table of any length" for d in ("events", "progress/done", "truth/contacts")},
    ("recording", "objects/fill", "nan"): "NaN marks a non-vessel",
    # Subtask indices index the recipe's list, which the file does not carry: not bounded above.
    ("recording", "progress/subtask", "out_of_range"): "subtask indices are the recipe's",
    ("recording", "progress/done", "out_of_range"): "subtask indices are the recipe's",
    # The grasped object's index is the recording's (−1 unknown), not bounded by the labels file.
    ("labels", "grasps/object", "out_of_range"): "object indices are the recording's",
    # A demo's affordance group is optional (demos of other programs); 255 is a pixel value.
    ("demos", "data/demo_0/affordance", "delete"): "optional",
    ("demos", "data/demo_0/affordance/object_centroids", "delete"): "optional (files written before it existed)",
    ("demos", "data/demo_0/obs/agentview_rgb", "out_of_range"): "255 is a valid pixel",
    ("demos", "data/demo_0/obs/eye_in_hand_rgb", "out_of_range"): "255 is a valid pixel",
}
# Streams written for other loaders (robomimic's next_obs, LIBERO's ee_states) and robomimic's
# filter keys: g2p reads obs/ and the demos themselves, so any damage to these leaves what it reads valid.
FOR_OTHER_LOADERS = ("data/demo_0/next_obs", "data/demo_0/obs/ee_states", "mask")


def accepted(kind, name, damage):
    if kind == "demos" and any(name == p or name.startswith(p + "/") for p in FOR_OTHER_LOADERS):
        return "read by other loaders, not by g2p"
    return ACCEPTED.get((kind, name, damage))


def run(args, timeout=120):
    try:
        return subprocess.run([G2P] + args, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None


def written(outputs):
    """Outputs that exist with content (an output folder holding only its lock is not output)."""
    out = []
    for o in outputs:
        if os.path.isdir(o):
            if [f for f in os.listdir(o) if f != ".lock"]:
                out.append(o)
        elif os.path.exists(o):
            out.append(o)
    return out


pending = []


def case(name, args, names, outputs, accepted=None):
    """One damaged input, to be refused naming `names` (a string the message must contain). The
    damaged inputs (arguments under bad*/) are copied into a folder of the case's own and its
    outputs put there too, so the cases can run in parallel after the damages are made."""
    where = os.path.join("cases", str(len(pending)))
    os.makedirs(where)
    moved = {}
    for a in args:
        if a.startswith("bad") and os.path.exists(a):
            dst = os.path.join(where, a)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            (shutil.copytree if os.path.isdir(a) else shutil.copy)(a, dst)
            moved[a] = dst
    for o in outputs:
        moved[o] = os.path.join(where, o)
    pending.append((name, [moved.get(a, a) for a in args], names, [moved[o] for o in outputs], accepted))


def check(name, args, names, outputs, accepted):
    p = run(args)
    problems = []
    if p is None:
        problems.append("timed out")
    elif accepted:
        if p.returncode != 0:
            problems.append(f"a valid variation ({accepted}) was refused: exit {p.returncode}: {p.stderr.strip()[-300:]}")
    else:
        if p.returncode < 0:
            problems.append(f"killed by signal {-p.returncode}")
        elif p.returncode not in (1, 2):
            problems.append(f"exit {p.returncode}")
        if names not in p.stderr:
            problems.append(f"message does not name {names!r}: {p.stderr.strip()[-300:]!r}")
        if written(outputs):
            problems.append(f"wrote {written(outputs)}")
        if "HDF5-DIAG" in p.stderr or "infinite loop" in p.stderr:
            problems.append("the HDF5 library's own error stack was printed")
    return name, problems, accepted


def run_pending():
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        for name, problems, accepted in pool.map(lambda c: check(*c), pending):
            if problems:
                failures.append(f"{name}: " + "; ".join(problems))
            else:
                counts["accepted as valid" if accepted else "refused"] += 1
    pending.clear()
    shutil.rmtree("cases", ignore_errors=True)


def must(cond, what):
    if not cond:
        sys.exit(f"setup failed: {what}")


# ---- valid inputs, made by g2p --------------------------------------------------------------
os.chdir(TMP)
must(run(["play", "--players", "2", "--minutes", "0.3", "--seed", "5", "--out", "rec"]).returncode == 0, "play")
must(run(["play", "--players", "1", "--minutes", "0.2", "--seed", "6", "--out", "other"]).returncode == 0, "play 2")
recs = sorted(f"rec/{f}" for f in os.listdir("rec") if f.endswith(".h5"))
must(run(["extract", "--out", "rec/labels.h5"] + recs).returncode == 0, "extract")
must(run(["features", "--labels", "rec/labels.h5", "--out", "feat", "--stride", "8"]).returncode == 0, "features")
must(run(["pretrain", "--features", "feat", "--out", "ck.safetensors", "--steps", "3", "--batch", "4",
          "--eval-every", "3"]).returncode == 0, "pretrain")
must(run(["demos", "--task", "bowl_on_plate", "--num", "2", "--seed", "3", "--out", "demos.h5"]).returncode == 0, "demos")
index = json.load(open("feat/index.json"))
np.save("f.npy", np.load("feat/" + index["shards"][0]["features"])[:3])


# ---- damages --------------------------------------------------------------------------------
def truncations(path):
    n = os.path.getsize(path)
    return sorted({0, 7, 64, 2048, n // 8, n // 4, n // 2, 3 * n // 4, n - 1} - {n})


def h5_items(path):
    items = []
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: items.append((name, isinstance(obj, h5py.Dataset))))
    return items


def h5_damages(path, limit_datasets=None, inf=True):
    """(dataset, damage, function(open file)) for every dataset of an HDF5 file (each startup of
    g2p costs ~0.35 s of dynamic linking, so Inf is left to the formats where NaN is not the same
    check)."""
    out = []
    for name, is_dataset in h5_items(path):
        if limit_datasets and not any(name.startswith(p) for p in limit_datasets):
            continue
        out.append((name, "delete", lambda f, n=name: f.__delitem__(n)))
        if not is_dataset:
            continue
        with h5py.File(path, "r") as f:
            d = f[name]
            shape, dtype = d.shape, d.dtype
        if len(shape) == 0:
            continue
        out.append((name, "retype", lambda f, n=name: (f.__delitem__(n), f.create_dataset(n, data=np.bytes_("x")))))
        if shape[0] > 0:
            def shorten(f, n=name):
                a = f[n][()]
                del f[n]
                f.create_dataset(n, data=a[:-1])
            out.append((name, "shorten", shorten))
        if dtype.kind == "f" and np.prod(shape) > 0:
            def nan(f, n=name):
                a = f[n][()]
                a.reshape(-1)[0] = np.nan
                f[n][...] = a
            out.append((name, "nan", nan))
        if dtype.kind == "f" and np.prod(shape) > 0 and inf:
            def infinite(f, n=name):
                a = f[n][()]
                a.reshape(-1)[-1] = np.inf
                f[n][...] = a
            out.append((name, "inf", infinite))
        if dtype.kind in "iu" and np.prod(shape) > 0:
            def big(f, n=name):
                a = f[n][()]
                a.reshape(-1)[-1] = np.iinfo(a.dtype).max
                f[n][...] = a
            out.append((name, "out_of_range", big))
            if dtype.kind == "i":
                def neg(f, n=name):
                    a = f[n][()]
                    a.reshape(-1)[0] = -2
                    f[n][...] = a
                out.append((name, "out_of_range_neg", neg))
        if dtype.names:  # compound tables: an out-of-range field value in the last row
            def field(f, n=name, first=dtype.names[0]):
                a = f[n][()]
                a[-1][first] = np.iinfo(a.dtype[first]).max
                f[n][...] = a
            out.append((name, "out_of_range", field))
    return out


def damaged_h5(kind, src, dst_dir, command, names_of, outputs, limit=None, inf=True):
    os.makedirs(dst_dir, exist_ok=True)
    base = os.path.basename(src)
    for cut in truncations(src):
        dst = os.path.join(dst_dir, base)
        with open(src, "rb") as i, open(dst, "wb") as o:
            o.write(i.read(cut))
        case(f"{kind} truncated at {cut}", command(dst), names_of(dst), outputs)
    for name, damage, fn in h5_damages(src, limit, inf):
        dst = os.path.join(dst_dir, base)
        shutil.copy(src, dst)
        with h5py.File(dst, "r+") as f:
            fn(f)
        case(f"{kind} {name} {damage}", command(dst), names_of(dst), outputs, accepted(kind, name, damage))


# Recordings: read by extract.
damaged_h5("recording", recs[0], "bad_rec", lambda p: ["extract", "--out", "out.h5", p],
           lambda p: os.path.basename(p), ["out.h5"], inf=False)

# Labels: read by features (with the recordings beside them).
damaged_h5("labels", "rec/labels.h5", "bad_labels",
           lambda p: ["features", "--labels", p, "--recordings", "rec", "--out", "out_feat", "--stride", "16"],
           lambda p: os.path.basename(p), ["out_feat"])

# Demos: read (images too) by features --demos; demo_0 and the file's own attributes.
damaged_h5("demos", "demos.h5", "bad_demos", lambda p: ["features", "--demos", p, "--out", "out_dfeat"],
           lambda p: os.path.basename(p), ["out_dfeat"], limit=("data/demo_0",))
for attr in ("env_args", "total"):
    shutil.copy("demos.h5", "bad_demos/demos.h5")
    with h5py.File("bad_demos/demos.h5", "r+") as f:
        if attr == "env_args":
            f["data"].attrs["env_args"] = "not json"
        else:
            f["data"].attrs["total"] = 5
    case(f"demos attr {attr} damaged", ["train", "--learner", "act", "--demos", "bad_demos/demos.h5", "--out", "out_run",
                                         "--steps", "1"], "demos.h5", ["out_run"])
with h5py.File("bad_demos/demos.h5", "r+") as f:
    f["data/demo_0"].attrs["num_samples"] = 3
case("demos num_samples disagrees", ["features", "--demos", "bad_demos/demos.h5", "--out", "out_dfeat"], "demos.h5",
     ["out_dfeat"])


# Feature caches: read by pretrain.
def damaged_cache(name, edit, names="index.json"):
    shutil.rmtree("bad_feat", ignore_errors=True)
    shutil.copytree("feat", "bad_feat")
    edit("bad_feat")
    case(f"cache {name}", ["pretrain", "--features", "bad_feat", "--out", "out_ck.safetensors", "--steps", "1",
                           "--batch", "2"], names, ["out_ck.safetensors", "out_ck.safetensors.jsonl"])


def edit_index(fn):
    def edit(d):
        j = json.load(open(d + "/index.json"))
        fn(j)
        json.dump(j, open(d + "/index.json", "w"))
    return edit


shard = index["shards"][0]
for key in ("schema", "backbone", "channels", "grid", "storage", "settings", "episodes", "shards"):
    damaged_cache(f"index field {key} deleted", edit_index(lambda j, k=key: j.pop(k)))
    damaged_cache(f"index field {key} retyped",  # a value of another JSON type
                  edit_index(lambda j, k=key: j.__setitem__(k, 7 if isinstance(j[k], (list, dict, str)) else "x")))
for key in ("features", "targets", "rows", "key"):
    damaged_cache(f"shard field {key} deleted", edit_index(lambda j, k=key: j["shards"][0].pop(k)))
for rows in (0, -1, shard["rows"] + 1, shard["rows"] - 1):
    damaged_cache(f"shard rows {rows}", edit_index(lambda j, r=rows: j["shards"][0].__setitem__("rows", r)),
                  shard["features"] if rows > 0 else "index.json")
damaged_cache("shard listed twice", edit_index(lambda j: j["shards"].append(dict(j["shards"][0]))))
for name in ("../" + shard["features"], "/dev/zero", "."):  # a shard outside the cache's folder
    damaged_cache(f"shard file {name}", edit_index(lambda j, n=name: j["shards"][0].__setitem__("features", n)),
                  "expected a file name in the cache's folder")
damaged_cache("shard rows 2^62", edit_index(lambda j: j["shards"][0].__setitem__("rows", 2 ** 62)), "2^40 rows")
damaged_cache("incomplete cache", edit_index(lambda j: j.__setitem__("complete", False)))
damaged_cache("index not JSON", lambda d: open(d + "/index.json", "w").write("{ not json"))
damaged_cache("shard file missing", lambda d: os.remove(d + "/" + shard["features"]), shard["features"])
for cut in truncations("feat/" + shard["features"]):
    damaged_cache(f"shard truncated at {cut}", lambda d, c=cut: open(d + "/" + shard["features"], "r+b").truncate(c),
                  shard["features"])


def npy_edit(file, fn):
    def edit(d):
        a = np.load(d + "/" + file)
        fn(a)
        np.save(d + "/" + file, a)
    return edit


damaged_cache("NaN feature", npy_edit(shard["features"], lambda a: a.reshape(-1).__setitem__(5, np.nan)), shard["features"])
damaged_cache("Inf feature", npy_edit(shard["features"], lambda a: a.reshape(-1).__setitem__(9, np.inf)), shard["features"])
damaged_cache("NaN target", npy_edit(shard["targets"], lambda a: a.__setitem__((0, 0), np.nan)), shard["targets"])
damaged_cache("episode out of range", npy_edit(shard["targets"], lambda a: a.__setitem__((1, 13), 999)), shard["targets"])
damaged_cache("features of another width", lambda d: np.save(d + "/" + shard["features"],
              np.zeros((shard["rows"], 7, 16, 16), np.float32)), shard["features"])


# NPY features and checkpoints: read by affordance predict.
def predict(ck, npy):
    return ["affordance", "predict", "--checkpoint", ck, "--features-npy", npy, "--out", "out_pred"]


os.makedirs("bad", exist_ok=True)
for cut in truncations("f.npy"):
    open("bad/f.npy", "wb").write(open("f.npy", "rb").read()[:cut])
    case(f"npy truncated at {cut}", predict("ck.safetensors", "bad/f.npy"), "f.npy", ["out_pred"])
good = np.load("f.npy")
for label, arr in (("NaN", np.where(np.arange(good.size).reshape(good.shape) == 3, np.nan, good)),
                   ("Inf", np.where(np.arange(good.size).reshape(good.shape) == 3, np.inf, good)),
                   ("3-D", good[0]), ("2-D", good.reshape(good.shape[0], -1)),
                   ("another width", np.zeros((2, 7, 16, 16), np.float32)),
                   ("ints", good.astype(np.int32)), ("Fortran order", np.asfortranarray(good)),
                   ("finite but overflowing the heads", (good * 1e30).astype(np.float32))):
    np.save("bad/f.npy", arr.astype(arr.dtype, order="F" if label == "Fortran order" else "C"))
    if label == "Fortran order":  # numpy writes C order for a 4-D Fortran array only if asked
        with open("bad/f.npy", "wb") as fh:
            np.lib.format.write_array(fh, np.asfortranarray(good), allow_pickle=False)
    case(f"npy {label}", predict("ck.safetensors", "bad/f.npy"), "f.npy" if label != "another width" else "safetensors",
         ["out_pred"])
raw = open("f.npy", "rb").read()
for label, data in (("bad magic", b"\x93NUMPX" + raw[6:]), ("header garbage", raw[:10] + b"{'descr': <f4" + raw[23:])):
    open("bad/f.npy", "wb").write(data)
    case(f"npy {label}", predict("ck.safetensors", "bad/f.npy"), "f.npy", ["out_pred"])

ck = open("ck.safetensors", "rb").read()
for cut in truncations("ck.safetensors"):
    open("bad/ck.safetensors", "wb").write(ck[:cut])
    case(f"checkpoint truncated at {cut}", predict("bad/ck.safetensors", "f.npy"), "ck.safetensors", ["out_pred"])
hlen = int.from_bytes(ck[:8], "little")
header = json.loads(ck[8:8 + hlen])
first = sorted(k for k in header if k != "__metadata__")[0]


def damaged_header(label, fn):
    h = json.loads(json.dumps(header))
    fn(h)
    text = json.dumps(h).encode()
    text += b" " * (-len(text) % 8)
    open("bad/ck.safetensors", "wb").write(len(text).to_bytes(8, "little") + text + ck[8 + hlen:])
    case(f"checkpoint {label}", predict("bad/ck.safetensors", "f.npy"), "ck.safetensors", ["out_pred"])


damaged_header("dtype unknown", lambda h: h[first].__setitem__("dtype", "Q7"))
damaged_header("shape wrong", lambda h: h[first].__setitem__("shape", [3]))
damaged_header("offsets beyond data", lambda h: h[first].__setitem__("data_offsets", [0, 10 ** 9]))
damaged_header("offsets reversed", lambda h: h[first].__setitem__("data_offsets", [8, 0]))
damaged_header("tensor missing", lambda h: h.pop(first))
damaged_header("metadata not strings", lambda h: h["__metadata__"].__setitem__("g2p.step", 3))
damaged_header("another learner", lambda h: h["__metadata__"].__setitem__("g2p.learner", "act"))
open("bad/ck.safetensors", "wb").write((10 ** 12).to_bytes(8, "little") + ck[8:])
case("checkpoint header length huge", predict("bad/ck.safetensors", "f.npy"), "ck.safetensors", ["out_pred"])
open("bad/ck.safetensors", "wb").write(ck[:8] + b"[" + ck[9:])
case("checkpoint header not JSON", predict("bad/ck.safetensors", "f.npy"), "ck.safetensors", ["out_pred"])
start = 8 + hlen + header[first]["data_offsets"][0]
for label, value in (("NaN weight", np.float32(np.nan)), ("Inf weight", np.float32(np.inf))):
    open("bad/ck.safetensors", "wb").write(ck[:start] + value.tobytes() + ck[start + 4:])
    case(f"checkpoint {label}", predict("bad/ck.safetensors", "f.npy"), "ck.safetensors", ["out_pred"])

# Experiment configs: read by run --dry-run.
valid_ini = """[experiment]
tasks = bowl_on_plate
learners = act
methods = target_only
demos = 5
seeds = 0
rollouts = 2
"""
for label, text in (("unknown section", valid_ini + "[nonsense]\nx = 1\n"),
                    ("unknown key", valid_ini.replace("rollouts = 2", "rolouts = 2")),
                    ("seeds not a number", valid_ini.replace("seeds = 0", "seeds = zero")),
                    ("negative rollouts", valid_ini.replace("rollouts = 2", "rollouts = -2")),
                    ("zero demos", valid_ini.replace("demos = 5", "demos = 0")),
                    ("NaN learning rate", valid_ini + "[act]\nlr = nan\n"),
                    ("unknown task", valid_ini.replace("bowl_on_plate", "bowl_on_plat")),
                    ("unknown learner", valid_ini.replace("learners = act", "learners = acts")),
                    ("unknown method", valid_ini.replace("target_only", "target-only")),
                    ("unknown ablation", valid_ini + "ablations = k2\n"),
                    ("unknown learner key", valid_ini + "[act]\nchunk_sise = 10\n"),
                    ("duplicate key", valid_ini + "rollouts = 3\n"),
                    ("line without =", valid_ini + "tasks bowl_on_plate\n"),
                    ("empty tasks", valid_ini.replace("tasks = bowl_on_plate", "tasks =")),
                    ("no experiment section", "[act]\nsteps = 3\n"),
                    ("binary garbage", "\x00\x01\x02[\xff"),
                    ("negative learning rate", valid_ini + "[act]\nlr = -1\n"),
                    ("negative weight decay", valid_ini + "[learner]\nweight_decay = -0.1\n")):
    with open("bad/exp.ini", "w", encoding="latin-1") as fh:
        fh.write(text)
    case(f"config {label}", ["run", "bad/exp.ini", "--dry-run", "--store", "out_store"], "exp.ini", ["out_store"])

with open("bad/exp_bom.ini", "w", encoding="utf-8-sig") as fh:  # a byte-order mark, as some editors write
    fh.write(valid_ini)
case("config with a UTF-8 byte-order mark", ["run", "bad/exp_bom.ini", "--dry-run", "--store", "out_store"], "", [],
     accepted="a UTF-8 byte-order mark")
with open("bad/exp_line.ini", "w") as fh:
    fh.write(valid_ini + "# a comment\nlearners act\n")
case("config line without =: its line named", ["run", "bad/exp_line.ini", "--dry-run", "--store", "out_store"],
     f"exp_line.ini:{valid_ini.count(chr(10)) + 2}:", ["out_store"])
case("train --set lr=-1", ["train", "--learner", "act", "--demos", "demos.h5", "--set", "lr=-1", "--out", "out_run"],
     "'lr' must be at least 0", ["out_run"])

run_pending()

# ---- the reported defects' reproductions --------------------------------------------------------------
os.makedirs("short", exist_ok=True)
run(["play", "--players", "2", "--minutes", "0.1", "--seed", "5", "--out", "short"])
shutil.copy("rec/labels.h5", "short/labels.h5")
case("features: labels over shorter recordings of the same names",
     ["features", "--labels", "short/labels.h5", "--out", "out_feat"], "is not the recording", ["out_feat"])
shutil.copy("rec/labels.h5", "bad/old_labels.h5")
with h5py.File("bad/old_labels.h5", "r+") as f:
    for d in ("recordings_content", "recordings_frames", "recordings_seed"):
        del f[d]
case("features: labels without the recordings' identity (an older g2p's)",
     ["features", "--labels", "bad/old_labels.h5", "--recordings", "rec", "--out", "out_feat"],
     "has no /recordings_content", ["out_feat"])
shutil.copy("rec/labels.h5", "bad/far_labels.h5")
with h5py.File("bad/far_labels.h5", "r+") as f:
    f["frames/frame"][0] = 10 ** 7
case("features: a frame index of 10^7",
     ["features", "--labels", "bad/far_labels.h5", "--recordings", "rec", "--out", "out_feat"], "/frames/frame",
     ["out_feat"])
shutil.copy("rec/labels.h5", "bad/labels.h5")
with h5py.File("bad/labels.h5", "r+") as f:
    f["frames/uv"][0, 0] = np.nan
    f["frames/valid"][0] = 1
case("labels: NaN uv", ["features", "--labels", "bad/labels.h5", "--recordings", "rec", "--out", "out_feat"],
     "/frames/uv", ["out_feat"])
p = run(["pretrain", "--features", "feat", "--out", "out_lr.safetensors", "--steps", "30", "--batch", "4",
         "--lr", "1e30", "--eval-every", "5"])
case_ok = p.returncode == 1 and "non-finite" in p.stderr and not os.path.exists("out_lr.safetensors")
(counts.__setitem__("refused", counts["refused"] + 1) if case_ok else failures.append(f"pretrain --lr 1e30: {p.stderr}"))
with h5py.File("demos.h5", "r") as f:
    pass
shutil.copy("demos.h5", "bad/noargs.h5")
with h5py.File("bad/noargs.h5", "r+") as f:
    del f["data"].attrs["env_args"]
case("eval: replaying demos whose file names no task", ["eval", "--task", "bottle_on_cabinet", "--policy",
     "replay:bad/noargs.h5", "--rollouts", "1"], "names no task", [])
case("pretrain: --batch beyond the cache's rows", ["pretrain", "--features", "feat", "--out", "out_b.safetensors",
     "--steps", "2", "--batch", "100000000000"], "exceeds the cache's", ["out_b.safetensors", "out_b.safetensors.jsonl"])
case("analyze: one recording given twice", ["analyze", recs[0], "./" + recs[0]], "given twice", [])
case("eval: a cache of the wrong kind", ["affordance", "eval", "--checkpoint", "ck.safetensors", "--features", "feat",
     "--target", "feat"], "expected one of 'demos'", [])
shutil.copy(recs[0], "bad/truth.h5")
with h5py.File("bad/truth.h5", "r+") as f:
    a = f["truth/contacts"][()]
    a[0]["object"] = 999
    f["truth/contacts"][...] = a
case("recording: /truth/contacts object out of range", ["extract", "--out", "out.h5", "bad/truth.h5"],
     "/truth/contacts", ["out.h5"])
shutil.copy(recs[1], "bad/damaged.h5")
open("bad/damaged.h5", "r+b").truncate(5000)
for i in range(4):  # the HDF5 error stack and "infinite loop closing library" came with 2 threads
    case(f"extract --threads 2 with a damaged recording among good ones ({i})",
         ["extract", "--threads", "2", "--out", "out.h5", recs[0], "bad/damaged.h5"], "damaged.h5", ["out.h5"])

# Stale temporaries of a dead writer are removed by the next write of the same file.
open("ck2.safetensors.tmp.999999", "w").write("stale")
shutil.copy("ck.safetensors", "ck_copy.safetensors")
p = run(["pretrain", "--features", "feat", "--out", "ck2.safetensors", "--steps", "2", "--batch", "2", "--eval-every", "2"])
if p.returncode != 0 or os.path.exists("ck2.safetensors.tmp.999999"):
    failures.append(f"a dead writer's temp survived the next write (exit {p.returncode})")
else:
    counts["refused"] += 1

# ---- outputs that are inputs: every output flag of every command, given each of its inputs -----
def digest(path):
    """Bytes of a file, or of every file under a folder, to see that nothing was written over."""
    if os.path.isdir(path):
        return {f: open(os.path.join(d, f), "rb").read() for d, _, fs in os.walk(path) for f in fs}
    return open(path, "rb").read()


shard_file = "feat/" + index["shards"][0]["features"]
OUTPUT_IS_INPUT = [  # (command with OUT where the output goes, the inputs it reads)
    (["extract", "--out", "OUT"] + recs, recs),
    (["features", "--labels", "rec/labels.h5", "--out", "OUT"], ["rec/labels.h5"]),
    (["pretrain", "--features", "feat", "--steps", "1", "--batch", "2", "--out", "OUT"], [shard_file, "feat/index.json"]),
    (["affordance", "predict", "--checkpoint", "ck.safetensors", "--features-npy", "f.npy", "--out", "OUT"],
     ["ck.safetensors", "f.npy"]),
    (["train", "--learner", "act", "--demos", "demos.h5", "--steps", "1", "--out", "OUT"], ["demos.h5"]),
    (["train", "--learner", "act", "--demos", "demos.h5", "--method", "ours", "--affordance", "ck.safetensors",
      "--steps", "1", "--out", "OUT"], ["ck.safetensors"]),
    (["eval", "--task", "bowl_on_plate", "--policy", "replay:demos.h5", "--rollouts", "1", "--record", "OUT"],
     ["demos.h5"]),
    (["render", recs[0], "--out", "OUT"], [recs[0]]),
]
for template, inputs in OUTPUT_IS_INPUT:
    for target in inputs:
        before = digest(target)
        p = run([target if a == "OUT" else a for a in template])
        what = f"{' '.join(template[:2])} with its output over its input {target}"
        if p is None or p.returncode not in (1, 2) or digest(target) != before or target not in p.stderr:
            failures.append(f"{what}: exit {None if p is None else p.returncode}, input unchanged "
                            f"{digest(target) == before}: {'' if p is None else p.stderr.strip()[-300:]}")
        else:
            counts["refused"] += 1


def wait_for_lock(path):
    """Until the first writer holds its lock (its PID written), at most 20 s."""
    for _ in range(400):
        if os.path.exists(path) and open(path).read().strip():
            return
        time.sleep(0.05)


# Two writers of one output: the second is refused naming the first's PID; the first finishes.
first_writer = subprocess.Popen([G2P, "pretrain", "--features", "feat", "--out", "locked.safetensors", "--steps",
                                 "400", "--batch", "8", "--eval-every", "100"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
wait_for_lock("locked.safetensors.lock")
p = run(["pretrain", "--features", "feat", "--out", "locked.safetensors", "--steps", "400", "--batch", "8"])
first_writer.wait()
if p.returncode == 1 and f"PID {first_writer.pid}" in p.stderr and first_writer.returncode == 0:
    counts["refused"] += 1
else:
    failures.append(f"a second writer of one output: exit {p.returncode}, {p.stderr.strip()!r}; "
                    f"first exit {first_writer.returncode}")
first_play = subprocess.Popen([G2P, "play", "--players", "2", "--minutes", "20", "--out", "play_dir"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
wait_for_lock("play_dir/.lock")
p = run(["play", "--players", "1", "--minutes", "0.1", "--seed", "9", "--out", "play_dir"])
first_play.wait()
if p.returncode == 1 and "another g2p is writing it" in p.stderr:
    counts["refused"] += 1
else:
    failures.append(f"two plays into one folder: exit {p.returncode}, {p.stderr.strip()!r}")

run_pending()
for f in failures:
    print("FAIL", f)
total = sum(counts.values())
print(f"hostile inputs: {total} cases: {counts['refused']} refused as they should be, "
      f"{counts['accepted as valid']} valid variations accepted; {len(failures)} failed")
sys.exit(1 if failures else 0)
