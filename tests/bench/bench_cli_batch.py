"""Per-query cost of `elbow solve forward --batch` end to end (read the CSV, solve, format,
write), as docs/equilibrium.md reports it: the wall time of a 200 000-query file minus that of
a 2 000-query file, divided by 198 000, so that start-up (loading the table) cancels. Median
of --repetitions runs per output form; also the CPU time (user + system) the same way.
Not run by CTest. On the paper's tables:

    build/apps/elbow import-table --csv tests/data/paper_force_tables.csv --out /tmp/paper.h5
    /usr/bin/python3 tests/bench/bench_cli_batch.py --elbow build/apps/elbow --table /tmp/paper.h5
"""

import argparse
import os
import resource
import statistics
import subprocess
import tempfile
import time


def write_queries(path, n):
    # The spread of BM_ForwardBatch (tests/bench/bench_equilibrium.cpp).
    with open(path, "w") as f:
        f.write("alpha_b,alpha_t,force_N\n")
        for i in range(n):
            f.write(f"{0.05 + 0.9 * (i % 37) / 36.0!r},{0.1 + 0.8 * (i % 11) / 10.0!r},{10.0 + (i % 7) * 8.0!r}\n")


def run(cmd):
    """Wall and CPU seconds of one run of cmd (its output goes to a file)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elbow", required=True)
    ap.add_argument("--table", required=True)
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--small", type=int, default=2000)
    ap.add_argument("--large", type=int, default=200000)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        small, large = os.path.join(tmp, "small.csv"), os.path.join(tmp, "large.csv")
        write_queries(small, args.small)
        write_queries(large, args.large)
        out = os.path.join(tmp, "out")
        for label, flags in (("json", ["--json"]), ("csv", ["--csv"]), ("text", [])):
            walls, cpus = [], []
            for _ in range(args.repetitions):
                base = [args.elbow, "solve", "forward", "--table", args.table, *flags, "--out", out, "--batch"]
                ws, cs = run(base + [small])
                wl, cl = run(base + [large])
                lines = sum(1 for _ in open(out))
                if lines < args.large:
                    raise SystemExit(f"{label}: {lines} lines for {args.large} queries")
                walls.append((wl - ws) / (args.large - args.small) * 1e6)
                cpus.append((cl - cs) / (args.large - args.small) * 1e6)
            print(f"{label:5s} {statistics.median(walls):7.3f} us/query wall (min {min(walls):.3f}), "
                  f"{statistics.median(cpus):7.3f} us/query CPU, {args.repetitions} runs")


if __name__ == "__main__":
    main()
