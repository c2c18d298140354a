"""Tracks too many for one machine, tessellated on a Dask cluster.

The dataset is a folder of Parquet files (the partitions), one row per point with the columns
``id, x, y, t``; every track's rows lie in one partition, in time order. Each partition becomes
one vertex file, ``part-NNNNN.npy`` (the ``.npy`` that ``splinetess tessellate -o v.npy``
writes: one catmull-rom curve per track through its points at its times, in the order of their
first rows). The workers read and write the storage themselves: nothing but file names passes
through the scheduler.

    python examples/dask_tracks.py make  data/tracks --tracks 100000 --partitions 16
    python examples/dask_tracks.py run   data/tracks out/vertices            # local cluster
    python examples/dask_tracks.py run   data/tracks out/vertices --scheduler tcp://head:8786
    python examples/dask_tracks.py run   data/tracks out/single --single     # one process

On a cluster, change the scheduler address and the two storage URLs (``s3://bucket/tracks``,
``gs://…``: any fsspec URL every worker reaches, with its filesystem package installed on the
workers); nothing else. Each worker process opens its GPU once, on its first partition, and
keeps it (``--backend gpu``).
"""

from __future__ import annotations

import argparse
import io
import time

import numpy as np


def make_dataset(url: str, tracks: int, partitions: int, seed: int = 0) -> list[str]:
    """Writes ``tracks`` random walks of 8 to 24 timed points into ``partitions`` Parquet files
    under ``url``; returns their URLs."""
    import fsspec
    import pandas as pd

    fs, root = fsspec.core.url_to_fs(url)
    fs.makedirs(root, exist_ok=True)
    rng = np.random.default_rng(seed)
    per = -(-tracks // partitions)
    files = []
    for p in range(partitions):
        ids = np.arange(p * per, min(tracks, (p + 1) * per))
        counts = rng.integers(8, 25, len(ids))
        total = int(counts.sum())
        start = np.repeat(rng.uniform(-1000, 1000, (len(ids), 2)), counts, axis=0)
        steps = rng.normal(size=(total, 2))
        # Cumulative sums per track: the global cumsum less each track's offset.
        first = np.concatenate([[0], np.cumsum(counts)[:-1]])
        walk = np.cumsum(steps, axis=0)
        walk -= np.repeat(walk[first] - steps[first], counts, axis=0)
        dt = rng.uniform(0.5, 2.0, total)
        t = np.cumsum(dt)
        t -= np.repeat(t[first] - dt[first], counts)
        frame = pd.DataFrame({
            "id": np.repeat(ids, counts),
            "x": start[:, 0] + walk[:, 0],
            "y": start[:, 1] + walk[:, 1],
            "t": t,
        })
        name = f"{root}/part-{p:05d}.parquet"
        with fs.open(name, "wb") as f:
            frame.to_parquet(f, index=False)
        files.append(fs.unstrip_protocol(name))
    return files


def tessellate_frame(frame, backend: str = "cpu", samples: int = 8) -> bytes:
    """The ``.npy`` bytes of one partition's vertices: a catmull-rom curve per track (centripetal,
    through every point at its time, ``samples`` vertices a segment)."""
    import splinetess

    scene = splinetess.Scene.from_tracks(
        frame["id"].to_numpy(),
        # pandas hands several columns over in Fortran order: the package reads C order.
        np.ascontiguousarray(frame[["x", "y"]].to_numpy()),
        times=frame["t"].to_numpy(),
        kind="catmull-rom",
        ends="extend",
        alpha=0.5,
        samples=samples,
    )
    vertices = splinetess.tessellate(scene, backend=backend)
    out = io.BytesIO()
    np.save(out, vertices)
    return out.getvalue()


def tessellate_file(source: str, target: str, backend: str = "cpu") -> int:
    """Reads the partition ``source``, writes its vertex file ``target``; returns its size."""
    import fsspec
    import pandas as pd

    with fsspec.open(source, "rb") as f:
        frame = pd.read_parquet(f)
    data = tessellate_frame(frame, backend)
    with fsspec.open(target, "wb") as f:
        f.write(data)
    return len(data)


def partitions(url: str) -> list[str]:
    """The dataset's Parquet files, in name order."""
    import fsspec

    fs, root = fsspec.core.url_to_fs(url)
    return [fs.unstrip_protocol(p) for p in sorted(fs.glob(f"{root}/*.parquet"))]


def targets(files: list[str], out_url: str) -> list[str]:
    import fsspec

    fs, root = fsspec.core.url_to_fs(out_url)
    fs.makedirs(root, exist_ok=True)
    stem = [f.rsplit("/", 1)[-1].rsplit(".", 1)[0] for f in files]
    return [fs.unstrip_protocol(f"{root}/{s}.npy") for s in stem]


def run_single(in_url: str, out_url: str, backend: str = "cpu") -> int:
    """Every partition in this process, one after another (the library uses every core)."""
    files = partitions(in_url)
    return sum(tessellate_file(f, t, backend) for f, t in zip(files, targets(files, out_url)))


def run_dask(in_url: str, out_url: str, client, backend: str = "cpu") -> int:
    """Every partition on the workers of ``client`` (a ``dask.distributed.Client``)."""
    if __name__ != "__main__":
        # Imported (by a test, a notebook) as a module the workers lack: send them this file.
        client.upload_file(__file__)
    files = partitions(in_url)
    futures = client.map(tessellate_file, files, targets(files, out_url), backend=backend,
                         pure=False)
    return sum(client.gather(futures))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    make = sub.add_parser("make", help="write a random dataset of tracks")
    make.add_argument("url")
    make.add_argument("--tracks", type=int, default=100_000)
    make.add_argument("--partitions", type=int, default=16)
    run = sub.add_parser("run", help="tessellate every partition")
    run.add_argument("url")
    run.add_argument("out")
    run.add_argument("--scheduler", help="a scheduler's address (default: a local cluster)")
    run.add_argument("--workers", type=int, default=2, help="local cluster: worker processes")
    run.add_argument("--single", action="store_true", help="in this process, without Dask")
    run.add_argument("--backend", choices=["cpu", "gpu"], default="cpu")
    args = parser.parse_args(argv)
    if args.command == "make":
        files = make_dataset(args.url, args.tracks, args.partitions)
        print(f"wrote {len(files)} partitions of {args.tracks} tracks to {args.url}")
        return
    start = time.perf_counter()
    if args.single:
        size = run_single(args.url, args.out, args.backend)
    else:
        from dask.distributed import Client, LocalCluster

        if args.scheduler:
            client = Client(args.scheduler)
        else:
            client = Client(LocalCluster(n_workers=args.workers, threads_per_worker=1,
                                         processes=True))
        with client:
            size = run_dask(args.url, args.out, client, args.backend)
    took = time.perf_counter() - start
    print(f"wrote {size / 1e6:.1f} MB of vertex files to {args.out} in {took:.2f} s")


if __name__ == "__main__":
    main()
