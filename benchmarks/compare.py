#!/usr/bin/python3
"""duet's C++ live step against its Python peers, side by side.

Runs the Google Benchmark binary with
    --benchmark_filter=BM_Session_Step --benchmark_format=json
    --benchmark_repetitions=N
and takes the user counters p50_ns and p99_ns of the benchmark whose name
starts with BM_Session_Step (median over the repetitions; the `_median`
aggregate is used only when the JSON holds no per-repetition entries). It
then runs peer_step.py (the same step in sklearn and in numpy, timed frame by
frame) with /usr/bin/python3 and prints a table of median and p99 ns per
step, with the peer/duet ratios.

Run, from the repository root once the C++ benchmarks are built:
    /usr/bin/python3 benchmarks/compare.py [--bench PATH] [--repetitions N]
        [--quick] [--frames N] [--seed S]
"""

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

BENCHMARK_PREFIX = "BM_Session_Step"
COUNTERS = ("p50_ns", "p99_ns")
DEFAULT_BENCH = "build/bench/benchmarks/duet_benchmarks"
DEFAULT_REPETITIONS = 3
PYTHON = "/usr/bin/python3"
REPO_ROOT = Path(__file__).resolve().parent.parent
PEER_SCRIPT = Path(__file__).resolve().parent / "peer_step.py"


class CompareError(Exception):
    """A problem worth one clear line to the user, then exit 1."""


# --------------------------------------------------------------------------
# duet's side: the Google Benchmark binary and its JSON


def find_bench(path):
    """The benchmark binary: path as given, else relative to the repo root."""
    given = Path(path)
    candidates = [given]
    if not given.is_absolute():
        candidates.append(REPO_ROOT / given)
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    tried = ", ".join(str(c) for c in dict.fromkeys(candidates))
    raise CompareError(
        f"C++ benchmark binary not found (tried {tried}); build the "
        f"duet_benchmarks target first, or pass --bench PATH")


def run_bench(bench, repetitions):
    """Run the binary for BM_Session_Step; return its parsed JSON."""
    command = [str(bench), f"--benchmark_filter={BENCHMARK_PREFIX}",
               "--benchmark_format=json",
               f"--benchmark_repetitions={repetitions}"]
    print("running: " + " ".join(command), file=sys.stderr, flush=True)
    try:
        done = subprocess.run(command, stdout=subprocess.PIPE, text=True,
                              check=False)
    except OSError as error:
        raise CompareError(f"cannot run {bench}: {error}") from error
    if done.returncode != 0:
        raise CompareError(f"{bench} exited with status {done.returncode}")
    return parse_json_text(done.stdout, str(bench))


def parse_json_text(text, source):
    """The JSON document in text, skipping anything printed before it."""
    start = text.find("{")
    if start < 0:
        raise CompareError(f"no JSON in the output of {source}")
    try:
        document, _ = json.JSONDecoder().raw_decode(text, start)
    except json.JSONDecodeError as error:
        raise CompareError(f"bad JSON from {source}: {error}") from error
    return document


def load_json_file(path):
    """A Google Benchmark JSON file written earlier (--bench-json)."""
    try:
        text = Path(path).read_text()
    except OSError as error:
        raise CompareError(f"cannot read {path}: {error}") from error
    return parse_json_text(text, path)


def is_aggregate(entry):
    return (entry.get("run_type") == "aggregate"
            or "aggregate_name" in entry)


def run_name(entry):
    """The benchmark a JSON entry belongs to, with any aggregate suffix cut."""
    if "run_name" in entry:
        return entry["run_name"]
    name = entry.get("name", "")
    suffix = "_" + entry.get("aggregate_name", "")
    if is_aggregate(entry) and name.endswith(suffix):
        return name[:-len(suffix)]
    return name


def duet_counters(document, wanted=None):
    """(run name, {counter: value}) of the BM_Session_Step benchmark.

    Each counter is the median of the per-repetition entries, or the
    `_median` aggregate when there are none.
    """
    entries = [e for e in document.get("benchmarks", [])
               if run_name(e).startswith(BENCHMARK_PREFIX)]
    names = list(dict.fromkeys(run_name(e) for e in entries))
    if not names:
        raise CompareError(f"no {BENCHMARK_PREFIX}* benchmark in the JSON")
    if wanted is None:
        chosen = names[0]
        if len(names) > 1:
            print(f"several benchmarks match {BENCHMARK_PREFIX}: "
                  f"{', '.join(names)}; using {chosen} "
                  f"(choose with --benchmark-name)",
                  file=sys.stderr)
    elif wanted in names:
        chosen = wanted
    else:
        raise CompareError(f"no benchmark named {wanted}; "
                           f"found {', '.join(names)}")

    mine = [e for e in entries if run_name(e) == chosen]
    for entry in mine:
        if entry.get("error_occurred"):
            raise CompareError(f"{chosen} failed: "
                               f"{entry.get('error_message', 'no message')}")
    runs = [e for e in mine if not is_aggregate(e)]
    if not runs:
        runs = [e for e in mine if e.get("aggregate_name") == "median"]
    if not runs:
        raise CompareError(f"{chosen}: neither repetitions nor a _median "
                           f"aggregate in the JSON")

    values = {}
    for counter in COUNTERS:
        samples = [e[counter] for e in runs if counter in e]
        if not samples:
            raise CompareError(f"{chosen} has no user counter {counter}")
        values[counter] = statistics.median(samples)
    return chosen, values


# --------------------------------------------------------------------------
# The peers' side: peer_step.py


def run_peers(python, args):
    """Run peer_step.py; return its JSON records (one per variant)."""
    command = [python, str(PEER_SCRIPT), "--seed", str(args.seed)]
    if args.quick:
        command.append("--quick")
    if args.frames is not None:
        command += ["--frames", str(args.frames)]
    if args.knn is not None:
        command += ["--knn", args.knn]
    print("running: " + " ".join(command), file=sys.stderr, flush=True)
    try:
        done = subprocess.run(command, stdout=subprocess.PIPE, text=True,
                              check=False)
    except OSError as error:
        raise CompareError(f"cannot run {python}: {error}") from error
    if done.returncode != 0:
        raise CompareError(f"peer_step.py exited with status "
                           f"{done.returncode}")
    records = [json.loads(line) for line in done.stdout.splitlines()
               if line.startswith("{")]
    if not records:
        raise CompareError("peer_step.py printed no results")
    return records


# --------------------------------------------------------------------------
# The table


def table_rows(duet_name, duet, peers):
    """Rows of (variant, median, p99, median ratio, p99 ratio)."""
    rows = [(f"duet C++ ({duet_name})", duet["p50_ns"], duet["p99_ns"],
             1.0, 1.0)]
    for peer in peers:
        label = f"{peer['name']} ({peer['knn']})"
        rows.append((label, peer["median_ns"], peer["p99_ns"],
                     ratio(peer["median_ns"], duet["p50_ns"]),
                     ratio(peer["p99_ns"], duet["p99_ns"])))
    return rows


def ratio(peer, duet):
    return peer / duet if duet > 0 else float("inf")


def format_table(rows):
    header = ("variant", "median ns", "p99 ns", "median peer/duet",
              "p99 peer/duet")
    body = [(label, f"{median:,.0f}", f"{p99:,.0f}", f"{r_median:.2f}",
             f"{r_p99:.2f}")
            for label, median, p99, r_median, r_p99 in rows]
    widths = [max(len(row[i]) for row in [header] + body)
              for i in range(len(header))]
    lines = []
    for row in [header] + body:
        cells = [row[0].ljust(widths[0])]
        cells += [cell.rjust(width) for cell, width in zip(row[1:],
                                                           widths[1:])]
        lines.append("  ".join(cells))
    lines.insert(1, "  ".join("-" * width for width in widths))
    return "\n".join(lines)


# --------------------------------------------------------------------------


def positive_int(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError("must be at least 1")
    return value


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        description="duet's C++ live step against its Python peers.")
    parser.add_argument("--bench", default=DEFAULT_BENCH,
                        help="Google Benchmark binary (default "
                             f"{DEFAULT_BENCH}, relative to the current "
                             "directory or else to the repository root)")
    parser.add_argument("--bench-json", metavar="FILE",
                        help="read this Google Benchmark JSON instead of "
                             "running --bench")
    parser.add_argument("--benchmark-name", metavar="NAME",
                        help="exact run name when several benchmarks match "
                             f"{BENCHMARK_PREFIX}")
    parser.add_argument("--repetitions", type=positive_int,
                        default=DEFAULT_REPETITIONS,
                        help="--benchmark_repetitions for the binary "
                             f"(default {DEFAULT_REPETITIONS})")
    parser.add_argument("--python", default=PYTHON,
                        help=f"interpreter for peer_step.py (default "
                             f"{PYTHON})")
    parser.add_argument("--frames", type=positive_int,
                        help="timed frames per peer (peer_step.py --frames)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of peer_step.py (default 0)")
    parser.add_argument("--quick", action="store_true",
                        help="peer_step.py --quick")
    parser.add_argument("--knn", choices=("auto", "ckdtree", "argpartition"),
                        help="kNN of the numpy peer (peer_step.py --knn)")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    try:
        if args.bench_json:
            document = load_json_file(args.bench_json)
        else:
            document = run_bench(find_bench(args.bench), args.repetitions)
        duet_name, duet = duet_counters(document, args.benchmark_name)
        peers = run_peers(args.python, args)
    except CompareError as error:
        print(f"compare.py: {error}", file=sys.stderr)
        return 1
    print(format_table(table_rows(duet_name, duet, peers)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
