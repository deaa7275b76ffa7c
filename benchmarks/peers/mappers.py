#!/usr/bin/python3
"""duet's nonlinear mappers against scikit-learn and a plain-numpy ESN, same data, one run.

duet_map_tool writes one windowed mapping data set (HHI waving, user_1 -> user_2, per-frame
body frame, both people through PCA d = 6, window w = 10: about 2 500 training frames of 60
inputs and 6 outputs, pair 4 held out; synthetic defense takes when the HHI data is
missing). Then every row fits the same training frames in both libraries and scores the
held-out sequences, replayed frame by frame (the ESN's state runs through each sequence):

    mlp adam     MLPRegressor(32 tanh, adam, 200 epochs)    vs Mlp{hidden 32, Adam, 200 epochs}
    mlp lbfgs    MLPRegressor(32 tanh, lbfgs, 500 iter.)    vs Mlp{hidden 32, Lbfgs, 500}
    esn          numpy ESN (200 units, leak 0.3, rho 0.9)   vs Esn{same, search off}

Both MLPs see standardised inputs and outputs (duet standardises inside; scikit-learn is
given StandardScaler-scaled data, the scaling counted in its time) and neither stops early,
so the iteration counts agree. The duet-only rows show the defaults: Mlp with its automatic
size and early stopping, Esn with its automatic search. Times are medians of --repeat fits;
"ratio" is peer time / duet time; "error" is the mean Euclidean distance between predicted
and recorded held-out outputs (PCA units).

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE /usr/bin/python3 benchmarks/peers/mappers.py \
        [--tool build/gcc/benchmarks/duet_map_tool] [--repeat 3] [--data ../shared/data]
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.neural_network import MLPRegressor
from sklearn.preprocessing import StandardScaler

DEFAULT_TOOL = "build/gcc/benchmarks/duet_map_tool"


def read_matrix(path):
    raw = np.fromfile(path, dtype="<i8", count=2)
    values = np.fromfile(path, dtype="<f8", offset=16)
    return values.reshape((int(raw[0]), int(raw[1])), order="F")


def load(prefix, part):
    x = read_matrix(f"{prefix}.{part}.x.bin").T
    y = read_matrix(f"{prefix}.{part}.y.bin").T
    lengths = read_matrix(f"{prefix}.{part}.lengths.bin").astype(int).ravel()
    return x, y, lengths


def mean_error(predicted, recorded):
    return float(np.linalg.norm(predicted - recorded, axis=1).mean())


def sklearn_mlp(train, test, solver, iterations, seed):
    x, y, _ = train
    start = time.perf_counter()
    xs, ys = StandardScaler().fit(x), StandardScaler().fit(y)
    model = MLPRegressor(hidden_layer_sizes=(32,), activation="tanh", solver=solver,
                         alpha=1e-4, batch_size=200, learning_rate_init=1e-3,
                         max_iter=iterations, tol=0.0, n_iter_no_change=iterations + 1,
                         early_stopping=False, random_state=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        model.fit(xs.transform(x), ys.transform(y))
    seconds = time.perf_counter() - start
    predicted = ys.inverse_transform(model.predict(xs.transform(test[0])))
    return seconds, mean_error(predicted, test[1])


class NumpyEsn:
    """A plain leaky-integrator ESN: x <- (1-a) x + a tanh(W_in [1; u] + W x), a ridge
    readout on [1; u; x] after a washout of each sequence; inputs and outputs standardised."""

    def __init__(self, units, rho, leak, scaling, connectivity, bias, ridge, washout, seed):
        self.units, self.rho, self.leak, self.scaling = units, rho, leak, scaling
        self.connectivity, self.bias, self.ridge, self.washout = connectivity, bias, ridge, washout
        self.rng = np.random.default_rng(seed)

    def states(self, u, lengths):
        drive = u @ self.w_in[:, 1:].T + self.w_in[:, 0]
        out = np.empty((len(u), self.units))
        at = 0
        for n in lengths:
            x = np.zeros(self.units)
            for t in range(at, at + n):
                x = (1 - self.leak) * x + self.leak * np.tanh(drive[t] + self.w @ x)
                out[t] = x
            at += n
        return out

    def fit(self, u, y, lengths):
        self.mu, self.su = u.mean(0), u.std(0) + (u.std(0) == 0)
        self.my, self.sy = y.mean(0), y.std(0) + (y.std(0) == 0)
        us, ys = (u - self.mu) / self.su, (y - self.my) / self.sy
        n, p = self.units, u.shape[1]
        self.w_in = self.rng.uniform(-self.scaling, self.scaling, (n, p + 1))
        self.w_in[:, 0] = self.rng.uniform(-self.bias, self.bias, n)
        w = self.rng.uniform(-1, 1, (n, n)) * (self.rng.random((n, n)) < self.connectivity)
        self.w = w * (self.rho / np.max(np.abs(np.linalg.eigvals(w))))
        x = self.states(us, lengths)
        keep = np.concatenate([np.arange(a + self.washout, a + m)
                               for a, m in zip(np.cumsum(lengths) - lengths, lengths)])
        z = np.hstack([np.ones((len(us), 1)), us, x])[keep]
        zm, ym = z[:, 1:].mean(0), ys[keep].mean(0)
        zc, yc = z[:, 1:] - zm, ys[keep] - ym
        normal = zc.T @ zc + self.ridge * len(zc) * np.eye(zc.shape[1])
        self.w_out = np.linalg.solve(normal, zc.T @ yc)
        self.b_out = ym - zm @ self.w_out

    def predict(self, u, lengths):
        us = (u - self.mu) / self.su
        z = np.hstack([us, self.states(us, lengths)])
        return (z @ self.w_out + self.b_out) * self.sy + self.my


def numpy_esn(train, test, seed):
    x, y, lengths = train
    start = time.perf_counter()
    esn = NumpyEsn(200, 0.9, 0.3, 1.0, 0.1, 0.2, 1e-6, 20, seed)
    esn.fit(x, y, lengths)
    seconds = time.perf_counter() - start
    return seconds, mean_error(esn.predict(test[0], test[2]), test[1])


def duet(tool, prefix, repeat, *options):
    run = subprocess.run([tool, "fit", "--in", prefix, "--repeat", str(repeat), *options],
                         check=True, capture_output=True, text=True)
    report = json.loads(run.stdout)
    return statistics.median(report["seconds"]), report["error"], report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tool", default=DEFAULT_TOOL)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--data", default=None, help="reference-data folder (holding hhi/)")
    args = parser.parse_args()
    if not Path(args.tool).exists():
        sys.exit(f"mappers.py: no duet_map_tool at {args.tool} (build the benchmarks first)")
    with tempfile.TemporaryDirectory() as folder:
        prefix = str(Path(folder) / "set")
        extra = ["--data", args.data] if args.data else []
        generated = subprocess.run([args.tool, "generate", "--out", prefix, *extra], check=True,
                                   capture_output=True, text=True)
        info = json.loads(generated.stdout)
        train, test = load(prefix, "train"), load(prefix, "test")
        print(f"data: {info['source']}; {len(train[0])} training frames x {train[0].shape[1]} "
              f"inputs -> {train[1].shape[1]} outputs, {len(test[0])} held-out frames")
        print(f"{'row':<26} {'peer ms':>9} {'duet ms':>9} {'ratio':>7} {'peer error':>11} "
              f"{'duet error':>11}")

        def row(label, peer, ours):
            times = [peer() for _ in range(args.repeat)]
            peer_seconds = statistics.median(t[0] for t in times)
            seconds, error, _ = ours
            print(f"{label:<26} {peer_seconds * 1e3:>9.1f} {seconds * 1e3:>9.1f} "
                  f"{peer_seconds / seconds:>6.1f}x {times[0][1]:>11.4f} {error:>11.4f}",
                  flush=True)

        row("mlp adam 200 (32 tanh)", lambda: sklearn_mlp(train, test, "adam", 200, 0),
            duet(args.tool, prefix, args.repeat, "--mapper", "mlp", "--hidden", "32",
                 "--solver", "adam", "--epochs", "200"))
        row("mlp lbfgs 500 (32 tanh)", lambda: sklearn_mlp(train, test, "lbfgs", 500, 0),
            duet(args.tool, prefix, args.repeat, "--mapper", "mlp", "--hidden", "32",
                 "--solver", "lbfgs", "--epochs", "500"))
        row("esn 200 units", lambda: numpy_esn(train, test, 0),
            duet(args.tool, prefix, args.repeat, "--mapper", "esn"))
        for label, options in (
                ("duet Linear (ridge 1e-6)", ["--mapper", "linear"]),
                ("duet Mlp defaults", ["--mapper", "mlp", "--validation", "0.1",
                                       "--epochs", "500"]),
                ("duet Esn with search", ["--mapper", "esn", "--candidates", "24"])):
            seconds, error, report = duet(args.tool, prefix, args.repeat, *options)
            settings = {k: v for k, v in report.items()
                        if k not in ("mapper", "seconds", "error", "frames")}
            print(f"{label:<26} {'':>9} {seconds * 1e3:>9.1f} {'':>7} {'':>11} {error:>11.4f}"
                  f"  {settings}", flush=True)


if __name__ == "__main__":
    main()
