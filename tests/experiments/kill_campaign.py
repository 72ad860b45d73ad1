#!/usr/bin/env python3
"""The kill campaign: each long-running command killed with SIGKILL at several moments and stopped
with SIGTERM at two more, then run again to the end. The outputs must equal an uninterrupted run's
(byte for byte, or dataset for dataset where HDF5 may lay out a resumed file differently), no
temporary may be left behind, and the step logs must hold every step exactly once. A SIGTERM must
also be handled at once: exit status 143, a message saying so, and no temporary or lock file left
even before the rerun (only resumable .partial files may stay); one that arrives before the
program could install its handler, when nothing is written yet, may end it by the default action.

Usage: kill_campaign.py PATH/TO/g2p TMP_DIR
"""
import glob
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py

G2P, TMP = os.path.abspath(sys.argv[1]), sys.argv[2]
# (fraction of the uninterrupted run's wall time, signal)
MOMENTS = tuple((m, signal.SIGKILL) for m in (0.1, 0.25, 0.45, 0.65, 0.85)) + tuple(
    (m, signal.SIGTERM) for m in (0.35, 0.75))
failures = []
runs = 0
kills = {}  # per command: kills that hit it while running


def h5_digest(path):
    """Every dataset's bytes and every attribute, by name: the content, not the file layout."""
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        def add(name, obj):
            h.update(name.encode())
            for k in sorted(obj.attrs):
                h.update(k.encode() + repr(obj.attrs[k]).encode())
            if isinstance(obj, h5py.Dataset):
                h.update(obj[()].tobytes() if obj.dtype.kind != "O" else repr(list(obj[()])).encode())
        add("/", f)
        f.visititems(add)
    return h.hexdigest()


def digest(path, exclude=()):
    """A folder: each file's digest by relative path (JSON files minus `exclude` keys)."""
    if os.path.isfile(path):
        files = {os.path.basename(path): path}
    else:
        files = {os.path.relpath(p, path): p for p in glob.glob(path + "/**", recursive=True) if os.path.isfile(p)}
    out = {}
    for rel, p in sorted(files.items()):
        if rel.endswith(".lock") or os.path.basename(rel) in ("log.txt",):
            continue
        if p.endswith(".h5"):
            out[rel] = h5_digest(p)
        elif p.endswith(".json"):
            j = json.load(open(p))
            for k in exclude:
                j.pop(k, None)
            out[rel] = json.dumps(j, sort_keys=True)
        else:
            out[rel] = hashlib.sha256(open(p, "rb").read()).hexdigest()
    return out


def run(args, out_dir):
    return subprocess.run([G2P] + [a.replace("{OUT}", out_dir) for a in args], capture_output=True, text=True)


def check_logs(name, out_dir, log_glob):
    for log in glob.glob(os.path.join(out_dir, log_glob)):
        steps = [json.loads(l)["step"] for l in open(log)]
        if steps != list(range(1, len(steps) + 1)):
            failures.append(f"{name}: {log} holds steps {steps[:5]}… not 1..{len(steps)} once each")


def check_stopped(name, out, proc, stderr):
    """After a SIGTERM that hit the running command: handled, said, and nothing unfinished left (a
    command already past its last write when the signal came may finish instead, status 0). A
    signal that came before the program installed its handler (while the process was still being
    loaded: on a loaded machine a short command's 35 % can fall there) ends it by the default
    action; that is accepted only if the command had written nothing yet."""
    written = [f for f in glob.glob(out + "/**", recursive=True) if os.path.isfile(f)]
    if proc.returncode == -signal.SIGTERM and not written and not stderr:
        return
    if proc.returncode != 0 and (proc.returncode != 143 or "stopped by SIGTERM" not in stderr):
        failures.append(f"{name}: SIGTERM gave status {proc.returncode} and said {stderr[-200:]!r}, "
                        "expected 143 and 'stopped by SIGTERM'")
    left = [f for f in glob.glob(out + "/**", recursive=True)
            if ".tmp." in os.path.basename(f) or f.endswith(".lock") or os.path.basename(f) == ".lock"]
    if left:
        failures.append(f"{name}: SIGTERM left {left} before any rerun")


def kill_while_running(name, args, out, delay, sig):
    """Starts the command into a fresh `out` and sends `sig` after `delay` s. A command that ended
    first was not killed: its outputs are wiped and it is tried again at half the delay, a few
    times, because a run of a fraction of a second ends early or late by the start-up's jitter
    alone. Returns whether the signal hit the running command."""
    for _ in range(4):
        shutil.rmtree(out, ignore_errors=True)
        os.makedirs(out)
        proc = subprocess.Popen([G2P] + [a.replace("{OUT}", out) for a in args], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        running = proc.poll() is None
        proc.send_signal(sig)
        _, stderr = proc.communicate()
        if running:
            if sig == signal.SIGTERM:
                check_stopped(name, out, proc, stderr)
            return True
        delay /= 2
    return False


def campaign(name, args, outputs, log_glob=None, exclude=()):
    """args: the command, {OUT} for the output folder; outputs: what to compare, under {OUT}."""
    global runs
    ref = os.path.join(TMP, name, "ref")
    os.makedirs(ref)
    t0 = time.time()
    p = run(args, ref)
    wall = time.time() - t0
    if p.returncode != 0:
        failures.append(f"{name}: the uninterrupted run failed: {p.stderr[-400:]}")
        return
    want = {o: digest(os.path.join(ref, o), exclude) for o in outputs}
    killed = 0
    for m, sig in MOMENTS:
        how = f"{'killed' if sig == signal.SIGKILL else 'stopped'} at {m:.0%}"
        out = os.path.join(TMP, name, f"{sig.name}_{m}")
        killed += kill_while_running(f"{name} {how}", args, out, m * wall, sig)
        p = run(args, out)
        runs += 1
        if p.returncode != 0:
            failures.append(f"{name} {how}: the rerun failed: {p.stderr[-400:]}")
            continue
        got = {o: digest(os.path.join(out, o), exclude) for o in outputs}
        for o in outputs:
            if got[o] != want[o]:
                differ = sorted(k for k in set(got[o]) | set(want[o]) if got[o].get(k) != want[o].get(k))
                failures.append(f"{name} {how}: {o} differs from the uninterrupted run's in {differ}")
        temps = [f for f in glob.glob(out + "/**", recursive=True) if ".tmp." in os.path.basename(f)
                 or f.endswith(".partial")]
        if temps:
            failures.append(f"{name} {how}: temporaries left: {temps}")
        if log_glob:
            check_logs(f"{name} {how}", out, log_glob)
    kills[name] = killed
    if killed < 4:
        failures.append(f"{name}: only {killed} of {len(MOMENTS)} signals hit the running command (it ran {wall:.2f} s)")


os.chdir(TMP)
base = os.path.join(TMP, "base")
os.makedirs(base)
subprocess.run([G2P, "play", "--players", "2", "--minutes", "0.3", "--seed", "5", "--out", base + "/rec"], check=True,
               capture_output=True)
recs = sorted(glob.glob(base + "/rec/kitchen_*.h5"))
subprocess.run([G2P, "extract", "--out", base + "/rec/labels.h5"] + recs, check=True, capture_output=True)
subprocess.run([G2P, "features", "--labels", base + "/rec/labels.h5", "--out", base + "/feat", "--stride", "4"],
               check=True, capture_output=True)
subprocess.run([G2P, "demos", "--task", "bowl_on_plate", "--num", "2", "--seed", "3", "--out", base + "/demos.h5"],
               check=True, capture_output=True)

campaign("play", ["play", "--players", "2", "--minutes", "0.5", "--seed", "7", "--out", "{OUT}/rec"], ["rec"])
# extract is fast (a tenth of a second for the base recordings): give it 3 minutes of two players
subprocess.run([G2P, "play", "--players", "2", "--minutes", "3", "--seed", "6", "--out", base + "/long"], check=True,
               capture_output=True)
campaign("extract", ["extract", "--out", "{OUT}/labels.h5"] + sorted(glob.glob(base + "/long/kitchen_*.h5")),
         ["labels.h5"])
campaign("features", ["features", "--labels", base + "/rec/labels.h5", "--out", "{OUT}/feat", "--stride", "2",
                      "--dr", "2"], ["feat"], exclude=("settings",))
campaign("pretrain", ["pretrain", "--features", base + "/feat", "--out", "{OUT}/ck.safetensors", "--steps", "200",
                      "--batch", "8", "--eval-every", "25"],
         ["ck.safetensors", "ck.safetensors.last.safetensors", "ck.safetensors.jsonl"], log_glob="*.jsonl")
campaign("demos", ["demos", "--task", "bowl_on_plate", "--num", "12", "--seed", "4", "--out", "{OUT}/demos.h5"],
         ["demos.h5"])
campaign("train", ["train", "--learner", "act", "--demos", base + "/demos.h5", "--steps", "60", "--set", "save_every=10",
                   "--set", "batch=4", "--set", "d_model=64", "--set", "feedforward=128", "--out", "{OUT}/run"],
         ["run"], log_glob="run/train.jsonl")
# A video goes through the same atomic write: a killed render leaves no half-written mp4 under
# its name, and the rerun's file equals the uninterrupted one's, byte for byte.
campaign("render", ["render", recs[0], "--to", "12", "--out", "{OUT}/video.mp4"], ["video.mp4"])

for f in failures:
    print("FAIL", f)
print(f"kill campaign: {len(kills)} commands × {len(MOMENTS)} signals (SIGKILL, SIGTERM) = {runs} reruns "
      f"({sum(kills.values())} while running: {kills}); {len(failures)} failed")
sys.exit(1 if failures else 0)
