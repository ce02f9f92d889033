"""A small modulus study from Python: the paper's heavy car over a 2 mm V-dip
on supports of 10 to 200 MPa, the runs in a thread pool (each runs in Rust
with the GIL released, so the pool uses every core), then RD = max rail
deflection / axle load against the modulus, with a power-law fit
RD = a M^b, and a plot if matplotlib is installed.

    python python/examples/modulus_study.py [--out rd-vs-modulus.png]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import time

import numpy as np

import railvti

#: A short passage over the dip (the leading wheel from 25.5 m to 28.5 m).
SCENARIO = """
name = "modulus-study"

[vehicle]
start_m = 25.5
end_m = 28.5

[[irregularity]]
kind = "v_dip"
x_m = 27.0
depth_mm = 2.0
length_m = 1.0
"""

MODULI_MPA = [10, 20, 40, 62.3, 100, 150, 200]


def run(modulus_mpa: float) -> dict:
    """One run: the summary of the dip case on a support of `modulus_mpa`."""
    r = railvti.simulate(SCENARIO, overrides={"track.support.modulus_mpa": modulus_mpa})
    return r.summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="rd-vs-modulus.png", help="the plot (needs matplotlib)")
    parser.add_argument("--threads", type=int, default=os.cpu_count() or 2)
    args = parser.parse_args()

    t0 = time.perf_counter()
    with cf.ThreadPoolExecutor(args.threads) as pool:
        summaries = list(pool.map(run, MODULI_MPA))
    wall = time.perf_counter() - t0

    rd = np.array([s["rd_mm_per_t"] for s in summaries])
    m = np.array(MODULI_MPA, dtype=float)
    b, log_a = np.polyfit(np.log(m), np.log(rd), 1)
    a = np.exp(log_a)
    print(f"{len(m)} runs in {wall:.2f} s on {args.threads} threads")
    print(f"{'modulus_mpa':>12} {'rd_mm_per_t':>12} {'max_contact_force_kn':>21} {'dynamic_factor':>15}")
    for mi, s in zip(m, summaries):
        print(f"{mi:12.1f} {s['rd_mm_per_t']:12.5f} {s['max_contact_force_kn']:21.2f} {s['dynamic_factor']:15.4f}")
    print(f"RD = {a:.4f} M^{b:.4f} (mm/t, M in MPa)")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(m, rd, "o", label="railvti")
    mm = np.geomspace(m.min(), m.max(), 100)
    ax.loglog(mm, a * mm**b, "-", label=f"RD = {a:.3f} M^{b:.3f}")
    ax.set_xlabel("rail support modulus M (MPa)")
    ax.set_ylabel("RD = max rail deflection / axle load (mm/t)")
    ax.set_title("Heavy car over a 2 mm V-dip, 160 km/h")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
