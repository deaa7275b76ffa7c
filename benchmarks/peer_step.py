#!/usr/bin/python3
"""Per-frame latency of a Python peer of duet's live step.

One live step takes a 24-channel user frame and writes a 24-channel
responder frame:

  (a) project the user frame to 6 dims with a PCA fitted on the user's
      training frames;
  (b) push that point into a sliding window of the last 10 projected points
      (filled with the first point at the start of a stream) and predict
      the responder's 6-dim PCA point with a ridge regressor trained on the
      flattened windows (oldest -> newest);
  (c) find the 8 nearest of the 10 000 responder training points (PCA
      space), compute LLE reconstruction weights (local Gram matrix,
      regularised by 1e-3 * trace, solve C w = 1, normalise) and write the
      weighted sum of those neighbours' 24-channel responder frames.

Two variants run the same maths: "sklearn" (PCA.transform, Ridge.predict,
NearestNeighbors(algorithm='kd_tree').kneighbors) and "numpy" (matrix
products; scipy.spatial.cKDTree for the kNN when scipy is installed, else a
brute-force np.argpartition). Both are fitted on the same seeded synthetic
data, checked to give the same output, then timed frame by frame with
time.perf_counter_ns over a fresh seeded user stream, after a warm-up. The
garbage collector is disabled while timing, as timeit does.

One JSON object per variant goes to stdout; library versions and the
cross-check go to stderr. OPENBLAS_* variables are read, never changed.

Run:
    /usr/bin/python3 benchmarks/peer_step.py [--frames N] [--seed S] [--quick]
        [--knn auto|ckdtree|argpartition]
"""

import argparse
import gc
import json
import os
import platform
import sys
import time

try:
    import numpy as np
    import sklearn
    from sklearn.decomposition import PCA
    from sklearn.linear_model import Ridge
    from sklearn.neighbors import NearestNeighbors
except ImportError as error:
    sys.exit(f"peer_step.py: {error}: run it with /usr/bin/python3, "
             "which has Debian's python3-numpy and python3-sklearn")

try:
    import scipy
    from scipy.spatial import cKDTree
except ImportError:
    scipy = None
    cKDTree = None

CHANNELS = 24
LATENT_DIM = 6
WINDOW = 10
NEIGHBOURS = 8
LLE_REG = 1e-3
RIDGE_ALPHA = 1.0

TRAIN_FRAMES = 10_000
FRAMES = 2_000
WARMUP = 200
QUICK_FRAMES = 300
QUICK_WARMUP = 50

RESPONDER_LAG = 5
WALK_STEP = 0.1
WALK_LEAK = 0.01
SMOOTH = 9
NOISE = 0.02
CHECK_TOL = 1e-8

KNN_SKLEARN = "sklearn.neighbors kd_tree"
KNN_CKDTREE = "scipy.spatial.cKDTree"
KNN_ARGPARTITION = "numpy argpartition (brute force)"


# --------------------------------------------------------------------------
# Synthetic data


class World:
    """Fixed linear maps from the latent space to the observed channels."""

    def __init__(self, rng):
        self.user_map = rng.standard_normal((LATENT_DIM, CHANNELS))
        # An orthogonal latent map keeps all six responder dims alive.
        self.resp_latent_map = np.linalg.qr(
            rng.standard_normal((LATENT_DIM, LATENT_DIM)))[0]
        self.resp_map = rng.standard_normal((LATENT_DIM, CHANNELS))

    def user_frames(self, latent, rng):
        """User frames (T x 24) seen from a latent path (T x 6)."""
        noise = NOISE * rng.standard_normal((len(latent), CHANNELS))
        return latent @ self.user_map + noise

    def responder_frames(self, latent, rng):
        """Responder frames (T x 24) driven by a (lagged) user latent path."""
        n = len(latent)
        resp_latent = (latent @ self.resp_latent_map
                       + NOISE * rng.standard_normal((n, LATENT_DIM)))
        noise = NOISE * rng.standard_normal((n, CHANNELS))
        return resp_latent @ self.resp_map + noise


def latent_walk(n, rng):
    """Smooth n x 6 latent path: a leaky cumulative sum, then smoothed.

    The sum of gaussian steps leaks (AR(1), time constant 1 / WALK_LEAK
    frames) and starts from its stationary spread, so that every
    trajectory, training or live, wanders over the same region and live
    queries land among the training points; a plain cumsum would drift
    off to where no training point is.
    """
    total = n + SMOOTH - 1
    steps = WALK_STEP * rng.standard_normal((total, LATENT_DIM))
    keep = 1.0 - WALK_LEAK
    walk = np.empty_like(steps)
    walk[0] = steps[0] / np.sqrt(1.0 - keep * keep)
    for t in range(1, total):
        walk[t] = keep * walk[t - 1] + steps[t]
    kernel = np.ones(SMOOTH) / SMOOTH
    return np.stack([np.convolve(walk[:, j], kernel, mode="valid")
                     for j in range(LATENT_DIM)], axis=1)


def make_data(seed, n_train, n_live):
    """Training user/responder frames and a fresh live user stream."""
    world_ss, train_ss, live_ss = np.random.SeedSequence(seed).spawn(3)
    world = World(np.random.default_rng(world_ss))

    rng = np.random.default_rng(train_ss)
    latent = latent_walk(n_train + RESPONDER_LAG, rng)
    user = world.user_frames(latent[RESPONDER_LAG:], rng)
    responder = world.responder_frames(latent[:n_train], rng)

    rng = np.random.default_rng(live_ss)
    live = world.user_frames(latent_walk(n_live, rng), rng)
    return user, responder, live


def windowed(points, width):
    """Rows t = points[t-width+1 .. t] flattened oldest -> newest.

    The start is padded with copies of the first point, as the live window
    is.
    """
    pad = np.repeat(points[:1], width - 1, axis=0)
    padded = np.concatenate([pad, points])
    view = np.lib.stride_tricks.sliding_window_view(padded, width, axis=0)
    # view is (T, dim, width); put time before dim, then flatten.
    return view.transpose(0, 2, 1).reshape(len(points), -1)


# --------------------------------------------------------------------------
# The live step


def lle_blend(neigh_points, query, neigh_frames, out):
    """Write the LLE reconstruction of query from its neighbours into out.

    neigh_points is k x 6 (one neighbour per row), so the local Gram matrix
    is D D^T with D = neigh_points - query (k x k).
    """
    k = len(neigh_points)
    diff = neigh_points - query
    gram = diff @ diff.T
    trace = np.trace(gram)
    gram.flat[::k + 1] += LLE_REG * trace if trace > 0 else LLE_REG
    weights = np.linalg.solve(gram, np.ones(k))
    weights /= weights.sum()
    np.dot(weights, neigh_frames, out=out)
    return out


class Stepper:
    """Shared state of a live step: the window and the output frame."""

    name = ""
    knn = ""

    def __init__(self, responder):
        self.responder = responder
        self.window = np.empty((WINDOW, LATENT_DIM))
        self.out = np.empty(CHANNELS)
        self.started = False

    def reset(self):
        """Start a new stream: the next point fills the whole window."""
        self.started = False

    def push(self, point):
        """Slide the window by one and put point last (newest)."""
        if self.started:
            self.window[:-1] = self.window[1:]
            self.window[-1] = point
        else:
            self.window[:] = point
            self.started = True

    def step(self, frame):
        """One live step: 24 user values in, 24 responder values out."""
        raise NotImplementedError


class SklearnStepper(Stepper):
    """The live step with scikit-learn estimators."""

    name = "sklearn"
    knn = KNN_SKLEARN

    def __init__(self, user, responder):
        super().__init__(responder)
        self.user_pca = PCA(LATENT_DIM, svd_solver="full").fit(user)
        resp_pca = PCA(LATENT_DIM, svd_solver="full")
        self.resp_points = resp_pca.fit_transform(responder)
        train_x = windowed(self.user_pca.transform(user), WINDOW)
        self.ridge = Ridge(alpha=RIDGE_ALPHA).fit(train_x, self.resp_points)
        self.nn = NearestNeighbors(n_neighbors=NEIGHBOURS,
                                   algorithm="kd_tree").fit(self.resp_points)

    def step(self, frame):
        self.push(self.user_pca.transform(frame.reshape(1, -1))[0])
        pred = self.ridge.predict(self.window.reshape(1, -1))
        idx = self.nn.kneighbors(pred, return_distance=False)[0]
        return lle_blend(self.resp_points[idx], pred[0],
                         self.responder[idx], self.out)


def pca_fit(data):
    """Exact PCA(6): mean and the top components (6 x channels)."""
    mean = data.mean(axis=0)
    _, _, vt = np.linalg.svd(data - mean, full_matrices=False)
    return mean, vt[:LATENT_DIM]


def ridge_fit(x, y):
    """Ridge with intercept, closed form; returns (coef, intercept)."""
    x_mean, y_mean = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - x_mean, y - y_mean
    gram = xc.T @ xc
    gram.flat[::len(gram) + 1] += RIDGE_ALPHA
    coef = np.linalg.solve(gram, xc.T @ yc)
    return coef, y_mean - x_mean @ coef


class NumpyStepper(Stepper):
    """The live step with plain numpy (and cKDTree if scipy is there)."""

    name = "numpy"

    def __init__(self, user, responder, knn):
        super().__init__(responder)
        mean, comps = pca_fit(user)
        self.proj = np.ascontiguousarray(comps.T)        # channels x 6
        self.proj_offset = mean @ self.proj
        resp_mean, resp_comps = pca_fit(responder)
        self.resp_points = (responder - resp_mean) @ resp_comps.T
        train_x = windowed(user @ self.proj - self.proj_offset, WINDOW)
        self.coef, self.intercept = ridge_fit(train_x, self.resp_points)
        self.knn = knn
        if knn == KNN_CKDTREE:
            self.tree = cKDTree(self.resp_points)
            self.neighbours = self._neighbours_tree
        else:
            self.points_t = np.ascontiguousarray(self.resp_points.T)
            self.dist2 = np.empty(len(self.resp_points))
            self.tmp = np.empty(len(self.resp_points))
            self.neighbours = self._neighbours_brute

    def _neighbours_tree(self, query):
        return self.tree.query(query, k=NEIGHBOURS)[1]

    def _neighbours_brute(self, query):
        # Exact squared distances, one coordinate at a time over the
        # transposed points (contiguous rows of 10 000), into reused buffers.
        dist2, tmp = self.dist2, self.tmp
        np.subtract(self.points_t[0], query[0], out=dist2)
        np.multiply(dist2, dist2, out=dist2)
        for row, value in zip(self.points_t[1:], query[1:]):
            np.subtract(row, value, out=tmp)
            np.multiply(tmp, tmp, out=tmp)
            np.add(dist2, tmp, out=dist2)
        idx = np.argpartition(dist2, NEIGHBOURS - 1)[:NEIGHBOURS]
        return idx[np.argsort(dist2[idx])]

    def step(self, frame):
        self.push(frame @ self.proj - self.proj_offset)
        pred = self.window.ravel() @ self.coef + self.intercept
        idx = self.neighbours(pred)
        return lle_blend(self.resp_points[idx], pred,
                         self.responder[idx], self.out)


# --------------------------------------------------------------------------
# Measurement


def run_warmup(stepper, frames):
    """Run the warm-up frames from a fresh stream; return their outputs."""
    stepper.reset()
    return np.array([stepper.step(frame).copy() for frame in frames])


def time_steps(stepper, frames):
    """Time each step separately (ns); the stream goes on from the warm-up."""
    times = np.empty(len(frames), dtype=np.int64)
    clock = time.perf_counter_ns
    step = stepper.step
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for i, frame in enumerate(frames):
            start = clock()
            step(frame)
            times[i] = clock() - start
    finally:
        if gc_was_enabled:
            gc.enable()
    return times


def summary(stepper, times):
    """The JSON record of one variant."""
    return {
        "name": stepper.name,
        "median_ns": int(round(float(np.median(times)))),
        "p99_ns": int(round(float(np.percentile(times, 99)))),
        "frames": int(len(times)),
        "knn": stepper.knn,
    }


def cross_check(first, second):
    """Say whether two variants wrote the same frames (warm-up outputs)."""
    if not len(first):
        return "cross-check skipped: no warm-up frames"
    diff = float(np.max(np.abs(first - second)))
    scale = 1.0 + float(np.max(np.abs(first)))
    verdict = "ok" if diff <= CHECK_TOL * scale else "MISMATCH"
    return (f"cross-check over {len(first)} warm-up frames: "
            f"max |sklearn - numpy| = {diff:.3g} ({verdict})")


def log(message):
    """One line of diagnostics on stderr."""
    print(message, file=sys.stderr, flush=True)


def log_environment():
    """Interpreter, library versions and BLAS variables (read only)."""
    log(f"python {platform.python_version()} ({sys.executable})")
    log(f"numpy {np.__version__}")
    log(f"sklearn {sklearn.__version__}")
    log(f"scipy {scipy.__version__ if scipy else 'not installed'}")
    blas_env = {key: value for key, value in sorted(os.environ.items())
                if key.startswith(("OPENBLAS_", "OMP_", "MKL_"))}
    log(f"environment: {blas_env or 'no OPENBLAS_/OMP_/MKL_ variables'}")


def parse_args(argv=None):
    parser = argparse.ArgumentParser(
        description="Per-frame latency of the Python peers of duet's step.")
    parser.add_argument("--frames", type=int, default=None,
                        help=f"timed frames per variant (default {FRAMES}, "
                             f"{QUICK_FRAMES} with --quick)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed for the synthetic data (default 0)")
    parser.add_argument("--quick", action="store_true",
                        help=f"{QUICK_FRAMES} timed frames after "
                             f"{QUICK_WARMUP} warm-up frames")
    parser.add_argument("--knn", choices=("auto", "ckdtree", "argpartition"),
                        default="auto",
                        help="kNN of the numpy variant (default: cKDTree "
                             "if scipy is installed, else argpartition)")
    args = parser.parse_args(argv)
    if args.frames is None:
        args.frames = QUICK_FRAMES if args.quick else FRAMES
    if args.frames < 1:
        parser.error("--frames must be at least 1")
    if args.knn == "ckdtree" and cKDTree is None:
        parser.error("--knn ckdtree needs scipy (python3-scipy)")
    return args


def numpy_knn(choice):
    """The kNN the numpy variant uses for a --knn choice."""
    if choice == "argpartition" or (choice == "auto" and cKDTree is None):
        return KNN_ARGPARTITION
    return KNN_CKDTREE


def main(argv=None):
    args = parse_args(argv)
    warmup = QUICK_WARMUP if args.quick else WARMUP
    log_environment()

    user, responder, live = make_data(args.seed, TRAIN_FRAMES,
                                      warmup + args.frames)
    steppers = [SklearnStepper(user, responder),
                NumpyStepper(user, responder, numpy_knn(args.knn))]
    log(f"train frames {TRAIN_FRAMES}, warm-up {warmup}, "
        f"timed {args.frames}, seed {args.seed}")

    warm, timed = live[:warmup], live[warmup:]
    outputs = [run_warmup(stepper, warm) for stepper in steppers]
    log(cross_check(*outputs))

    for stepper in steppers:
        times = time_steps(stepper, timed)
        print(json.dumps(summary(stepper, times)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
