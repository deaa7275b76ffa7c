#!/usr/bin/python3
"""duet's spline fits against scipy's, side by side in one run.

Runs duet's Google Benchmarks BM_SmoothingSpline_*, BM_CubicSpline_NotAKnot and
BM_AkimaSpline (benchmarks/filter_bench.cpp), then times the same fits on the same data with
scipy (Debian's python3-scipy): make_smoothing_spline(x, y) (GCV) and with lam=1e-3,
CubicSpline(x, y) (not-a-knot) and Akima1DInterpolator(x, y). Prints milliseconds per fit
and the ratio scipy/duet (> 1: duet is faster). The data: x = linspace(0, 10, n),
y = sin x + 0.1 sin 37x + 0.05 cos 101x, n = 1000 and 10000.

Run from the repository root once the benchmarks are built:
    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 benchmarks/peers/splines.py \
        --bench build/gcc/benchmarks/duet_benchmarks
"""

import argparse
import json
import subprocess
import sys
import timeit

import numpy as np
from scipy.interpolate import Akima1DInterpolator, CubicSpline, make_smoothing_spline


def curve(n):
    x = np.linspace(0.0, 10.0, n)
    return x, np.sin(x) + 0.1 * np.sin(37.0 * x) + 0.05 * np.cos(101.0 * x)


PEERS = {
    "BM_SmoothingSpline_Gcv": ("make_smoothing_spline (GCV)", lambda x, y: make_smoothing_spline(x, y)),
    "BM_SmoothingSpline_Lambda": ("make_smoothing_spline (lam=1e-3)",
                                  lambda x, y: make_smoothing_spline(x, y, lam=1e-3)),
    "BM_CubicSpline_NotAKnot": ("CubicSpline (not-a-knot)", lambda x, y: CubicSpline(x, y)),
    "BM_AkimaSpline": ("Akima1DInterpolator", lambda x, y: Akima1DInterpolator(x, y)),
}


def scipy_ms(fit, n, repeats):
    x, y = curve(n)
    number = max(1, int(0.2 / max(1e-6, timeit.timeit(lambda: fit(x, y), number=1))))
    return 1000.0 * min(timeit.repeat(lambda: fit(x, y), number=number, repeat=repeats)) / number


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", default="build/gcc/benchmarks/duet_benchmarks")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    names = "|".join(PEERS)
    try:
        out = subprocess.run([args.bench, f"--benchmark_filter=^({names})/",
                              "--benchmark_format=json"], check=True, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError) as e:
        sys.exit(f"splines.py: cannot run {args.bench}: {e}")
    duet_ms = {}
    for b in json.loads(out.stdout)["benchmarks"]:
        name, n = b["name"].split("/")[:2]
        scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6}[b["time_unit"]]
        duet_ms[(name, int(n))] = b["real_time"] * scale
    print(f"{'fit':36} {'n':>6} {'duet ms':>10} {'scipy ms':>10} {'scipy/duet':>11}")
    for (name, n), ms in sorted(duet_ms.items()):
        label, fit = PEERS[name]
        peer = scipy_ms(fit, n, args.repeats)
        print(f"{label:36} {n:6d} {ms:10.3f} {peer:10.3f} {peer / ms:11.1f}")


if __name__ == "__main__":
    main()
