"""How four runs in four threads compare with four in a row (the GIL is
released during a run, and each run uses one core).

    python python/bench/threads.py [--rounds 5]

Prints the wall time of each round's four runs in a row and in four threads,
and the ratio (threads / in a row); the median goes into docs/performance.md.
On a machine of n cores the ratio tends to max(1/n, 1/4) plus the share of a
run that holds the GIL (building the result arrays).
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import platform
import statistics
import time

import railvti

MODULI = [10, 40, 62.3, 200]


def one(modulus_mpa: float) -> float:
    return railvti.simulate(overrides={"track.support.modulus_mpa": modulus_mpa}).summary["rd_mm_per_t"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    one(62.3)  # warm
    ratios = []
    for r in range(args.rounds):
        t0 = time.perf_counter()
        in_a_row = [one(m) for m in MODULI]
        t1 = time.perf_counter()
        with cf.ThreadPoolExecutor(4) as ex:
            threaded = list(ex.map(one, MODULI))
        t2 = time.perf_counter()
        assert threaded == in_a_row, "threads changed the results"
        ratios.append((t2 - t1) / (t1 - t0))
        print(f"round {r}: in a row {t1 - t0:.3f} s, four threads {t2 - t1:.3f} s, ratio {ratios[-1]:.3f}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores: "
          f"median ratio {statistics.median(ratios):.3f} of {args.rounds} rounds")


if __name__ == "__main__":
    main()
