"""Throughput of elbow.Engine.forward_batch (table mode, newton) and the per-call cost of
Engine.forward from Python, on the paper's tables. Not run by CTest; run on one core:

    build/apps/elbow import-table --csv tests/data/paper_force_tables.csv --out /tmp/paper.h5
    taskset -c 0 env PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_python_batch.py --table /tmp/paper.h5

--threads 2 (without taskset) runs that many batches at once from Python threads.
"""

import argparse
import statistics
import threading
import time

import numpy as np

import elbow


def queries(n):
    # The spread of BM_ForwardBatch (tests/bench/bench_equilibrium.cpp).
    i = np.arange(n)
    return 0.05 + 0.9 * (i % 37) / 36.0, 0.1 + 0.8 * (i % 11) / 10.0, 10.0 + (i % 7) * 8.0


def timed(fn, repetitions):
    """Median wall and process CPU time of fn(), s (CPU time: what a shared core cannot hide)."""
    wall, cpu = [], []
    for _ in range(repetitions):
        start, start_cpu = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - start)
        cpu.append(time.process_time() - start_cpu)
    return statistics.median(wall), statistics.median(cpu)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--table", required=True)
    parser.add_argument("--queries", type=int, default=1_000_000)
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    engine = elbow.Engine(elbow.Table.open(args.table))
    ab, at, f = queries(args.queries)
    engine.forward_batch(ab[:1000], at[:1000], f[:1000])  # warm up

    def batches():
        threads = [threading.Thread(target=engine.forward_batch, args=(ab, at, f)) for _ in range(args.threads)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    s, cpu = timed(batches, args.repetitions)
    n = args.queries * args.threads
    print(f"forward_batch: {n} queries, {args.threads} thread(s), median of {args.repetitions}: wall {s:.3f} s -> "
          f"{n / s / 1e6:.2f} M queries/s; CPU {cpu:.3f} s -> {n / cpu / 1e6:.2f} M queries/s per core")

    calls = 20_000
    s, cpu = timed(lambda: [engine.forward(ab[i], at[i], f[i]) for i in range(calls)], args.repetitions)
    print(f"forward (one Result per call): wall {s / calls * 1e6:.2f} us/call, CPU {cpu / calls * 1e6:.2f} us/call")


if __name__ == "__main__":
    main()
