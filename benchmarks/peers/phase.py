#!/usr/bin/python3
"""duet::PhaseMapper's live step against the same step in numpy, side by side.

The numpy peer runs the plain single-tempo forward-filter update of
PhaseMapper::step (without the tempo bank and the user-offset estimate that
BM_PhaseMapper_Step runs by default, so duet does more work per step) on
a synthetic template HMM of the benchmark's shapes (N = 300 states, p = 24 and
p = 6 user features, q = 24 responder channels, max_skip 4), dense over all
states as numpy does it naturally (vectorised over the states, no beam):

  predict   P'(s) = sum over moves m = 0..4 of P(s - m) * moves[m], moves past
            the last state stay there (the first frame starts from state 0);
  emission  log e(s) = -0.5 * scale * sum_c ((x_c - mu_cs)^2 / var_cs
            + log var_cs), non-finite -> -inf, exp after subtracting the max;
  normalise P(s) = P'(s) e(s) / sum (the prediction alone if that sum is 0);
  outputs   y = R P (posterior-mean response), its per-channel spread
            sqrt(max(M2 P - y^2, 0)), the phase's posterior mean and standard
            deviation of s / (N - 1).

Nothing is fitted: the template is built directly (smooth curves of the
phase, noisy variances), and the live stream follows it at a drifting speed
with noise. Each step is timed alone with time.perf_counter_ns after a
warm-up, the garbage collector disabled, cycling through the stream and
restarting the filter at its end, as the C++ benchmark does.

With --bench PATH it also runs duet's Google Benchmark binary (the
duet_benchmarks target, or a standalone build of benchmarks/phase_bench.cpp)
with --benchmark_filter=BM_PhaseMapper_Step --benchmark_format=json
--benchmark_repetitions=N and prints one table: duet's time per step (median
of the repetitions' real time), the states in its beam, numpy's median and
p99 per step, and the ratio numpy / duet. It reuses benchmarks/compare.py to
find the binary and read its JSON.

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 \
        benchmarks/peers/phase.py [--bench build/bench/benchmarks/duet_benchmarks]
        [--repetitions 5] [--frames 3000] [--seed 0]
"""

import argparse
import gc
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import compare  # noqa: E402  (benchmarks/compare.py)

STATES = 300
RESPONDER = 24
FEATURES = (24, 6)
MAX_SKIP = 4
EMISSION_SCALE = 1.0
BENCHMARK = "BM_PhaseMapper_Step"
STREAM = 300
WARMUP = 300
FRAMES = 3000
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def log(message):
    """One line of diagnostics on stderr."""
    print(message, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------
# The synthetic template HMM and stream


def curves(rows, phase, rng):
    """rows x len(phase) values sin(2 pi (f phase + o)), f in [0.5, 2]."""
    frequency = rng.uniform(0.5, 2.0, (rows, 1))
    offset = rng.uniform(0.0, 1.0, (rows, 1))
    return np.sin(2.0 * np.pi * (frequency * phase + offset))


class Hmm:
    """A template of STATES frames and its transitions, as PhaseMapper keeps."""

    def __init__(self, p, rng):
        grid = np.linspace(0.0, 1.0, STATES)
        self.mean = curves(p, grid, rng)                               # p x N
        variance = 0.05 ** 2 * rng.uniform(0.5, 2.0, (p, STATES))
        self.inverse_variance = 1.0 / variance
        self.log_variance = np.log(variance)
        self.response = curves(RESPONDER, grid, rng)                   # q x N
        response_variance = 0.05 ** 2 * rng.uniform(0.5, 2.0, (RESPONDER, STATES))
        self.second_moment = response_variance + self.response ** 2
        moves = np.array([0.2, 0.6, 0.15, 0.03, 0.02])
        self.moves = moves / moves.sum()
        self.grid = grid                                               # s / (N - 1)
        self.grid2 = grid * grid

    def stream(self, frames, rng):
        """frames x p user frames walking the template at 0.7..1.3 states per frame."""
        position, out = 0.0, np.empty((frames, self.mean.shape[0]))
        for t in range(frames):
            position = min(position + 1.0 + 0.3 * np.sin(t / 20.0), STATES - 1.0)
            out[t] = self.mean[:, int(round(position))]
        return out + 0.05 * rng.standard_normal(out.shape)


# --------------------------------------------------------------------------
# The step


class DenseFilter:
    """PhaseMapper::step (fully observed, beam 0) vectorised over all states."""

    name = "numpy dense"

    def __init__(self, hmm):
        self.hmm = hmm
        self.start = np.zeros(STATES)
        self.start[:MAX_SKIP + 1] = hmm.moves
        self.probability = np.zeros(STATES)
        self.started = False
        self.phase = self.phase_spread = 0.0
        self.spread = np.zeros(RESPONDER)

    def reset(self):
        self.started = False

    def step(self, x):
        h = self.hmm
        if self.started:
            prob = self.probability
            predicted = prob * h.moves[0]
            for m in range(1, MAX_SKIP + 1):
                predicted[m:] += h.moves[m] * prob[:-m]
                predicted[-1] += h.moves[m] * prob[-m:].sum()
        else:
            predicted = self.start.copy()
            self.started = True
        d = h.mean - x[:, None]
        log_emission = -0.5 * EMISSION_SCALE * (d * d * h.inverse_variance
                                                + h.log_variance).sum(axis=0)
        log_emission[~np.isfinite(log_emission)] = -np.inf
        best = log_emission.max()
        emission = (np.exp(log_emission - best) if np.isfinite(best)
                    else np.ones(STATES))
        post = predicted * emission
        total = post.sum()
        if not (total > 0.0 and np.isfinite(total)):
            post, total = predicted, predicted.sum()
        post /= total
        self.probability = post
        y = h.response @ post
        self.spread = np.sqrt(np.maximum(h.second_moment @ post - y * y, 0.0))
        self.phase = float(post @ h.grid)
        self.phase_spread = float(np.sqrt(max(post @ h.grid2
                                              - self.phase ** 2, 0.0)))
        return y


def time_steps(filt, stream, warmup, frames):
    """ns of each of `frames` timed steps after `warmup` untimed ones."""
    times = np.empty(frames, dtype=np.int64)
    clock, step, t = time.perf_counter_ns, filt.step, 0
    filt.reset()
    for _ in range(warmup):
        step(stream[t])
        t += 1
        if t == len(stream):
            t = 0
            filt.reset()
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for i in range(frames):
            start = clock()
            step(stream[t])
            times[i] = clock() - start
            t += 1
            if t == len(stream):
                t = 0
                filt.reset()
    finally:
        if gc_was_enabled:
            gc.enable()
    return times


def check_tracks(hmm, stream):
    """The filter must follow the stream (a sanity check, not a timing)."""
    filt = DenseFilter(hmm)
    filt.reset()
    phases = []
    for x in stream:
        filt.step(x)
        phases.append(filt.phase)
    return float(np.max(np.abs(np.diff(phases)) * (STATES - 1)))


def numpy_side(args):
    """{p: (median ns, p99 ns)} of the dense numpy step."""
    results = {}
    for p in FEATURES:
        rng = np.random.default_rng([args.seed, p])
        hmm = Hmm(p, rng)
        stream = hmm.stream(STREAM, rng)
        jump = check_tracks(hmm, stream)
        times = time_steps(DenseFilter(hmm), stream, WARMUP, args.frames)
        results[p] = (float(np.median(times)), float(np.percentile(times, 99)))
        log(f"numpy p = {p}: {args.frames} steps timed, median "
                    f"{results[p][0]:,.0f} ns, p99 {results[p][1]:,.0f} ns "
                    f"(largest phase move {jump:.1f} states per frame)")
    return results


# --------------------------------------------------------------------------
# duet's side: the Google Benchmark binary


def duet_side(bench, repetitions):
    """{(p, beam arg): (median ns per step, states in the beam)}."""
    command = [str(bench), f"--benchmark_filter={BENCHMARK}/",
               "--benchmark_format=json",
               f"--benchmark_repetitions={repetitions}"]
    log("running: " + " ".join(command))
    try:
        done = subprocess.run(command, stdout=subprocess.PIPE, text=True,
                              check=False)
    except OSError as error:
        raise compare.CompareError(f"cannot run {bench}: {error}") from error
    if done.returncode != 0:
        raise compare.CompareError(f"{bench} exited with status "
                                   f"{done.returncode}")
    document = compare.parse_json_text(done.stdout, str(bench))
    runs = {}
    for entry in document.get("benchmarks", []):
        name = compare.run_name(entry)
        if not name.startswith(BENCHMARK + "/") or compare.is_aggregate(entry):
            continue
        if entry.get("error_occurred"):
            raise compare.CompareError(f"{name} failed: "
                                       f"{entry.get('error_message')}")
        scale = TO_NS[entry.get("time_unit", "ns")]
        runs.setdefault(name, []).append(
            (entry["real_time"] * scale, entry.get("states", float("nan"))))
    if not runs:
        raise compare.CompareError(f"no {BENCHMARK} runs in the JSON of "
                                   f"{bench}")
    out = {}
    for name, samples in runs.items():
        p, beam = (int(part) for part in name.split("/")[1:3])
        out[(p, beam)] = (statistics.median(s[0] for s in samples),
                          statistics.median(s[1] for s in samples))
    return out


# --------------------------------------------------------------------------


def format_table(header, rows):
    widths = [max(len(row[i]) for row in [header] + rows)
              for i in range(len(header))]
    lines = ["  ".join([row[0].ljust(widths[0])]
                       + [c.rjust(w) for c, w in zip(row[1:], widths[1:])])
             for row in [header] + rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="PhaseMapper's step in duet and in numpy, side by side.")
    parser.add_argument("--bench", help="duet's Google Benchmark binary "
                        "(without it, only numpy runs)")
    parser.add_argument("--repetitions", type=compare.positive_int, default=5,
                        help="--benchmark_repetitions (default 5)")
    parser.add_argument("--frames", type=compare.positive_int, default=FRAMES,
                        help=f"timed numpy steps per p (default {FRAMES})")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the synthetic HMM (default 0)")
    args = parser.parse_args(argv)
    log(f"numpy {np.__version__}, python {sys.version.split()[0]}")
    try:
        duet = (duet_side(compare.find_bench(args.bench), args.repetitions)
                if args.bench else {})
    except compare.CompareError as error:
        print(f"phase.py: {error}", file=sys.stderr)
        return 1
    peer = numpy_side(args)
    header = ("p", "beam", "duet ns/step", "duet states", "numpy ns/step",
              "numpy p99 ns", "numpy/duet")
    rows = []
    for p in FEATURES:
        median, p99 = peer[p]
        beams = sorted({b for (q, b) in duet if q == p}, reverse=True) or [None]
        for beam in beams:
            if beam is None:
                rows.append((str(p), "-", "-", "-", f"{median:,.0f}",
                             f"{p99:,.0f}", "-"))
                continue
            ns, states = duet[(p, beam)]
            label = "exact" if beam == 0 else f"1e-{beam}"
            rows.append((str(p), label, f"{ns:,.0f}", f"{states:.1f}",
                         f"{median:,.0f}", f"{p99:,.0f}",
                         f"{compare.ratio(median, ns):.1f}"))
    print(f"PhaseMapper step, N = {STATES} states, q = {RESPONDER}, "
          f"max_skip {MAX_SKIP}; numpy is dense (all {STATES} states)")
    print(format_table(header, rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
