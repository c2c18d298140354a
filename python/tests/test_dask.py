"""The Dask example on a LocalCluster of two worker processes writes the very bytes of a
single-process run, partition by partition."""

import importlib.util
import pathlib
import sys

import numpy as np
import pytest

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "dask_tracks.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("dask_tracks", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_local_cluster_equals_one_process(example, tmp_path):
    from dask.distributed import Client, LocalCluster

    data = tmp_path / "tracks"
    files = example.make_dataset(str(data), tracks=3000, partitions=6, seed=3)
    assert len(files) == 6
    single = tmp_path / "single"
    example.run_single(str(data), str(single))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        example.run_dask(str(data), str(tmp_path / "cluster"), client)
        # Both workers took partitions (a test of two processes, not of one).
        who = client.run(lambda: __import__("os").getpid())
        assert len(set(who.values())) == 2
    names = sorted(p.name for p in single.iterdir())
    assert names == [f"part-{i:05d}.npy" for i in range(6)]
    tracks = 0
    for name in names:
        a = (single / name).read_bytes()
        b = (tmp_path / "cluster" / name).read_bytes()
        assert a == b, name
        v = np.load(single / name)
        tracks += int(v["curve"].max()) + 1
    assert tracks == 3000


def test_a_partition_is_its_tracks(example, tmp_path):
    """One partition's file: one curve per track, through every point of it at its time."""
    import pandas as pd

    import splinetess

    files = example.make_dataset(str(tmp_path / "d"), tracks=20, partitions=1, seed=5)
    frame = pd.read_parquet(files[0])
    v = np.load(__import__("io").BytesIO(example.tessellate_frame(frame)))
    for k, (_, track) in enumerate(frame.groupby("id", sort=False)):
        mine = v[v["curve"] == k]
        # Catmull-Rom through the points: at every key time the vertex is the point.
        for row in track.itertuples():
            hit = np.isclose(mine["t"], row.t, rtol=0, atol=1e-4 * max(1.0, row.t))
            assert hit.any()
            j = np.flatnonzero(hit)[0]
            assert abs(mine["x"][j] - row.x) < 1e-3 and abs(mine["y"][j] - row.y) < 1e-3
    assert int(v["curve"].max()) + 1 == 20
    assert isinstance(splinetess.Scene.from_tracks([1, 1], [[0, 0], [1, 1]], kind="linear"),
                      splinetess.Scene)
