"""The Python package's goals (issue 27), measured as ratios in one run on this machine:

1. ``splinetess.tessellate`` of the 100 000-curve random scene (``random-scene --curves 100000
   --seed 3``) into numpy, from the scene file, against the CLI's ``tessellate -o v.npy``
   (parse, validate, tessellate, write), on each backend;
2. ``splinetess.evaluate`` of 10⁶ (curve, t) queries over 1 000 cubic curves, CPU and GPU,
   against scipy's ``BSpline.__call__`` and ``PPoly.__call__`` on the same curves (scipy is
   handed each curve's queries already grouped: the grouping is not timed);
3. the Dask example on a LocalCluster of 2 worker processes (one thread each) against one
   process using both cores, over 10⁵ tracks in 16 partitions.

    python python/bench/bench.py [--cli target/debug/splinetess] [--runs 5] [--skip dask]

Medians of ``--runs`` runs (Dask: ``--dask-runs``); every figure printed with its command.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import pathlib
import sys
import statistics
import subprocess
import tempfile
import time

import numpy as np

import splinetess

REPO = pathlib.Path(__file__).resolve().parents[2]


def median_time(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bench_tessellate(cli: str, runs: int, tmp: pathlib.Path) -> None:
    scene_path = tmp / "r100k.json"
    subprocess.run([cli, "random-scene", "--curves", "100000", "--seed", "3", "-o",
                    str(scene_path)], check=True)
    out = tmp / "v.npy"
    print("1. tessellate the 100 000-curve scene (random-scene --curves 100000 --seed 3)")
    for backend in ("gpu", "cpu"):
        cmd = [cli, "tessellate", str(scene_path), "-o", str(out), "--backend", backend]
        t_cli = median_time(lambda: subprocess.run(cmd, check=True), runs)
        rows = len(np.load(out, mmap_mode="r"))

        def python():
            v = splinetess.tessellate(splinetess.load(scene_path), backend=backend,
                                      derivatives=True)
            assert len(v) == rows

        t_py = median_time(python, runs)
        print(f"   {backend}: CLI `tessellate -o v.npy --backend {backend}` {t_cli:.3f} s, "
              f"splinetess.tessellate(load(path), derivatives=True) {t_py:.3f} s: "
              f"{t_py / t_cli:.2f}× the CLI's time ({rows} vertices, medians of {runs})")


def ppoly_of(s):
    """A 2-D BSpline's PPoly (scipy converts one coordinate at a time)."""
    from scipy import interpolate as si

    parts = [si.PPoly.from_spline((s.t, s.c[:, d], s.k)) for d in range(s.c.shape[1])]
    return si.PPoly(np.stack([p.c for p in parts], axis=-1), parts[0].x)


def bench_evaluate(runs: int) -> None:
    from scipy import interpolate as si

    rng = np.random.default_rng(1)
    curves, splines = [], []
    for _ in range(1000):
        x = np.arange(12, dtype=float)
        s = si.make_interp_spline(x, np.cumsum(rng.normal(size=(12, 2)), axis=0), k=3)
        splines.append(s)
        curves.append(splinetess.from_scipy(s))
    ppolys = [ppoly_of(s) for s in splines]
    scene = splinetess.Scene(curves)
    q = 1_000_000
    idx = rng.integers(0, 1000, q)
    t = rng.uniform(0, 11, q)
    groups = [np.flatnonzero(idx == c) for c in range(1000)]

    def scipy_bspline():
        out = np.empty((q, 2))
        for c, g in enumerate(groups):
            out[g] = splines[c](t[g])
        return out

    def scipy_ppoly():
        out = np.empty((q, 2))
        for c, g in enumerate(groups):
            out[g] = ppolys[c](t[g])
        return out

    expected = scipy_bspline()
    cpu = splinetess.evaluate(scene, t, curve=idx, backend="cpu")
    assert np.abs(cpu - expected).max() < 1e-9 * (np.abs(expected).max() + 1)
    gpu = splinetess.evaluate(scene, t, curve=idx, backend="gpu")
    assert np.abs(gpu - expected).max() < 1e-4 * (np.abs(expected).max() + 1)
    t_b = median_time(scipy_bspline, runs)
    t_p = median_time(scipy_ppoly, runs)
    t_cpu = median_time(lambda: splinetess.evaluate(scene, t, curve=idx, backend="cpu"), runs)
    t_gpu = median_time(lambda: splinetess.evaluate(scene, t, curve=idx, backend="gpu"), runs)
    print("2. evaluate 10⁶ (curve, t) queries over 1 000 cubic curves (12 points, 2-D)")
    print(f"   scipy BSpline.__call__ per curve {t_b:.3f} s, PPoly.__call__ {t_p:.3f} s; "
          f"splinetess.evaluate cpu {t_cpu:.3f} s ({t_b / t_cpu:.2f}× BSpline's speed, "
          f"{t_p / t_cpu:.2f}× PPoly's), gpu {t_gpu:.3f} s ({t_b / t_gpu:.2f}×, "
          f"{t_p / t_gpu:.2f}×) (medians of {runs})")


def bench_dask(runs: int, tmp: pathlib.Path) -> None:
    from dask.distributed import Client, LocalCluster

    spec = importlib.util.spec_from_file_location("dask_tracks",
                                                  REPO / "examples" / "dask_tracks.py")
    example = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = example
    spec.loader.exec_module(example)
    data = tmp / "tracks"
    example.make_dataset(str(data), tracks=100_000, partitions=16)
    t_one = median_time(lambda: example.run_single(str(data), str(tmp / "one")), runs)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        example.run_dask(str(data), str(tmp / "warm"), client)  # workers import, GPU opened
        t_dask = median_time(lambda: example.run_dask(str(data), str(tmp / "dask"), client),
                             runs)
    same = all((tmp / "one" / p.name).read_bytes() == p.read_bytes()
               for p in (tmp / "dask").iterdir())
    print("3. Dask: 10⁵ tracks in 16 Parquet partitions, tessellated (cpu) to 16 vertex files")
    print(f"   one process {t_one:.3f} s, LocalCluster of 2 worker processes × 1 thread "
          f"{t_dask:.3f} s: {t_one / t_dask:.2f}× one process's throughput; files equal: "
          f"{same} (medians of {runs})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_cli = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target")) / \
        "debug" / "splinetess"
    parser.add_argument("--cli", default=str(default_cli))
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--dask-runs", type=int, default=3)
    parser.add_argument("--skip", action="append", default=[],
                        choices=["tessellate", "evaluate", "dask"])
    args = parser.parse_args()
    print(f"adapter: {splinetess.gpu_name()}; {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as d:
        tmp = pathlib.Path(d)
        if "tessellate" not in args.skip:
            bench_tessellate(args.cli, args.runs, tmp)
        if "evaluate" not in args.skip:
            bench_evaluate(args.runs)
        if "dask" not in args.skip:
            bench_dask(args.dask_runs, tmp)


if __name__ == "__main__":
    main()
