#!/usr/bin/env python3
"""Runs the hostile-input classes against the built `elbow` binary and counts the outcomes.

Usage: scripts/hostile_inputs.py [--build build] [--flips 400] [--seed 1]

Classes: single bit flips in the shipped table (schema v1) and in a fresh schema-v2 table
(each read by `solve forward`); tables outside the domain written by `import-table` from
scaled CSVs; outputs that are not ours (symlink, directory, FIFO, character device when run as
root); bad CLI values and model files; checkpoint paths that are not checkpoints. An outcome
is a crash (signal), an internal error (exit 1), a hang (no exit within 30 s), a silent wrong
answer (exit 0 with another answer than the intact input gives, or exit 0 where a refusal is
due), an overwritten path, or fine (refused with exit 2/3 and one line, or the same answer).
Prints one line per class and the totals; exits 1 if any bad outcome was seen.
"""
import argparse
import os
import random
import shutil
import stat
import subprocess
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAD = ("crash", "internal", "hang", "silent_wrong", "overwritten")


def run(elbow, args):
    try:
        p = subprocess.run([elbow] + args, capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        return "hang", None, ""
    if p.returncode < 0:
        return "crash", p.returncode, p.stderr
    if p.returncode == 1:
        return "internal", 1, p.stderr
    return "exit", p.returncode, p.stdout if p.returncode == 0 else p.stderr


def refusal(outcome, code, text):
    """A refusal is exit 2 (or 3) with exactly one line on stderr."""
    if outcome != "exit":
        return outcome
    if code == 0:
        return "silent_wrong"
    return "fine" if code in (2, 3) and text.count("\n") == 1 else "internal"


def flips(elbow, table, n, rng, tmp, tally, label):
    query = ["solve", "forward", "--alpha-b", "0.5", "--alpha-t", "0", "--force", "10", "--no-live-fallback", "--json"]
    _, code, intact = run(elbow, query + ["--table", table])
    assert code == 0, "the intact table must answer"
    data = open(table, "rb").read()
    path = os.path.join(tmp, "flipped.h5")
    for _ in range(n):
        b = bytearray(data)
        k = rng.randrange(len(b))
        b[k] ^= 1 << rng.randrange(8)
        open(path, "wb").write(b)
        outcome, code, text = run(elbow, query + ["--table", path])
        if outcome == "exit" and code == 0:
            # The wall time differs run to run; every other key must match the intact answer.
            strip = lambda s: "\n".join(l for l in s.splitlines() if "wall_s" not in l)
            result = "fine" if strip(text) == strip(intact) else "silent_wrong"
        elif outcome == "exit":
            result = "fine" if code in (2, 3) and text.count("\n") == 1 else "internal"
        else:
            result = outcome
        tally(label, result)


def scaled_csv(src, dst, column, f):
    with open(src) as i, open(dst, "w") as o:
        for line in i:
            if line.startswith("#") or line.startswith("muscle") or not line.strip():
                o.write(line)
                continue
            cells = line.rstrip("\n").split(",")
            cells[column] = repr(f(float(cells[column])))
            o.write(",".join(cells) + "\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--flips", type=int, default=400)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    elbow = os.path.join(a.build, "apps", "elbow")
    rng = random.Random(a.seed)
    counts = {}

    def tally(label, result):
        counts.setdefault(label, {})
        counts[label][result] = counts[label].get(result, 0) + 1

    tmp = tempfile.mkdtemp(prefix="elbow_hostile_")
    try:
        csv = os.path.join(ROOT, "tests", "data", "paper_force_tables.csv")
        v2 = os.path.join(tmp, "paper_v2.h5")
        assert run(elbow, ["import-table", "--csv", csv, "--out", v2])[1] == 0
        shipped = os.path.join(tmp, "shipped.h5")
        shutil.copy(os.path.join(ROOT, "data", "elbow_table.h5"), shipped)
        flips(elbow, shipped, a.flips, rng, tmp, tally, "bit flips, shipped table")
        flips(elbow, v2, a.flips, rng, tmp, tally, "bit flips, fresh v2 table")

        # Tables outside the domain, from scaled CSVs: import-table must refuse to write them.
        for name, column, f in [("theta x10", 2, lambda x: 10 * x), ("alpha x2", 1, lambda x: 2 * x),
                                ("alpha -0.5", 1, lambda x: x - 0.5)]:
            src = os.path.join(tmp, "scaled.csv")
            out = os.path.join(tmp, "scaled.h5")
            scaled_csv(csv, src, column, f)
            r = refusal(*run(elbow, ["import-table", "--csv", src, "--out", out]))
            tally("domain (import-table)", "silent_wrong" if os.path.exists(out) else r)

        # Outputs that are not ours.
        target = os.path.join(tmp, "precious")
        open(target, "w").write("keep")
        link = os.path.join(tmp, "link.h5")
        os.symlink(target, link)
        d = os.path.join(tmp, "dir.h5")
        os.mkdir(d)
        fifo = os.path.join(tmp, "fifo.h5")
        os.mkfifo(fifo)
        outs = [link, d, fifo]
        if os.geteuid() == 0:
            dev = os.path.join(tmp, "null.h5")
            os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
            outs.append(dev)
        for out in outs:
            before = os.lstat(out)
            for cmd in (["import-table", "--csv", csv, "--out", out], ["tabulate", "--quiet", "--out", out]):
                r = refusal(*run(elbow, cmd))
                after = os.lstat(out)
                changed = stat.S_IFMT(after.st_mode) != stat.S_IFMT(before.st_mode) or open(target).read() != "keep"
                tally("outputs not ours", "overwritten" if changed else r)

        # CLI values and model files.
        fwd = ["solve", "forward", "--table", v2, "--no-live-fallback"]
        ok = ["--alpha-b", "0.5", "--alpha-t", "0", "--force", "10"]
        big = os.path.join(tmp, "big.toml")
        open(big, "w").write("#" * (1 << 20) + "\n")
        dup = os.path.join(tmp, "dup.csv")
        open(dup, "w").write("alpha_b,alpha_t,force_N,alpha_b\n0.5,0,10,0.9\n")
        cases = [fwd + ["--alpha-b", "", "--alpha-t", "0", "--force", "10"],
                 fwd + ["--alpha-b", "0.5", "--alpha-t", "", "--force", "10"],
                 fwd + ["--alpha-b", "0.5", "--alpha-t", "0", "--force", ""],
                 ["solve", "forward", "--table", ""] + ok, fwd + ok + ["--theta0", ""], fwd + ok + ["--tol", ""],
                 fwd + ok + ["--tol", "1e308"], fwd + ok + ["--tol", "0"], fwd + ok + ["--json=2"],
                 fwd + ok + ["--model", tmp], fwd + ok + ["--model", "/dev/zero"],
                 ["tabulate", "--out", os.path.join(tmp, "t.h5"), "--threads", "-1"],
                 ["tabulate", "--quiet", "--out", os.path.join(tmp, "t.h5"), "--theta", "10:150:0.0001"],
                 ["tabulate", "--quiet", "--out", os.path.join(tmp, "t.h5"), "--model", "/dev/zero"],
                 ["tabulate", "--quiet", "--out", os.path.join(tmp, "t.h5"), "--model", big],
                 ["material", "--muscle", "biceps", "--stretch", "1e8"], fwd + ["--batch", dup]]
        for c in cases:
            tally("CLI values", refusal(*run(elbow, c)))

        # Checkpoint paths that are not checkpoints.
        out = os.path.join(tmp, "ck.h5")
        os.mkdir(out + ".ckpt")
        tally("checkpoint paths", refusal(*run(elbow, ["tabulate", "--quiet", "--out", out, "--theta", "60,70",
                                                        "--alpha", "0,1"])))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    total = {}
    for label, c in counts.items():
        print(f"{label}: " + ", ".join(f"{k} {v}" for k, v in sorted(c.items())))
        for k, v in c.items():
            total[k] = total.get(k, 0) + v
    print("total: " + ", ".join(f"{k} {total.get(k, 0)}" for k in ("fine",) + BAD))
    return 1 if any(total.get(k, 0) for k in BAD) else 0


if __name__ == "__main__":
    raise SystemExit(main())
