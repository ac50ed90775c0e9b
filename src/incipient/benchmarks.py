"""Benchmarks (``make bench``): wall times measured here, printed and written as JSON.

Times are the median of repeated runs after a warm-up, on one core; they are measurements of
this machine, never assertions. ``python -m incipient.benchmarks --out FILE.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

from .parameters import Parameters
from .threshold import panel_curves


def timeit(fun, repeat=7, warmup=1):
    """Median and minimum wall time of ``fun()`` over ``repeat`` runs after ``warmup`` runs."""
    for _ in range(warmup):
        fun()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fun()
        times.append(time.perf_counter() - t)
    return statistics.median(times), min(times)


def machine() -> dict:
    """What the measurements ran on."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform()}


def bench_analytic_panel() -> dict:
    """One full panel's analytic curves: three modes, both regimes, 100 sizes each."""
    params = Parameters(f=0.75, alpha_deg=15.0, points=100)
    med, best = timeit(lambda: panel_curves(params))
    return {"name": "analytic panel (3 modes x 2 regimes x 100 sizes)", "median_s": med, "min_s": best,
            "target_s": 0.2}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=None, help="JSON file for the measurements")
    args = ap.parse_args(argv)
    results = {"machine": machine(), "benchmarks": [bench_analytic_panel()]}
    for b in results["benchmarks"]:
        print(f"{b['name']}: median {b['median_s'] * 1e3:.2f} ms, min {b['min_s'] * 1e3:.2f} ms "
              f"(target {b['target_s'] * 1e3:.0f} ms) on {results['machine']['cpu']}")
    if args.out:
        os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
        tmp = args.out + ".tmp"
        with open(tmp, "w") as fh:
            json.dump(results, fh, indent=2)
        os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
