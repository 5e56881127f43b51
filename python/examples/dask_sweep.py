"""The sweep of cluster_sweep.py on Dask: one future per Scenario object on a LocalCluster.

    python examples/dask_sweep.py [--scheduler ADDRESS] [--out dask_sweep.csv]

Without --scheduler it starts a LocalCluster of 2 single-threaded workers; on a cluster, start a
scheduler (`dask scheduler`) and workers (`dask worker SCHEDULER:8786`), or use dask-jobqueue's
SLURMCluster, and pass --scheduler SCHEDULER:8786. The table equals `skidpad sweep`'s
(tests/test_examples.py checks it).
"""

from __future__ import annotations

import argparse
import pathlib

from dask.distributed import Client, LocalCluster

import cluster_sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scheduler", default=None, help="a running Dask scheduler (default: a local cluster)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("dask_sweep.csv"))
    args = parser.parse_args()
    cluster = None if args.scheduler else LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
    with Client(args.scheduler or cluster) as client:
        futures = client.map(cluster_sweep.row, cluster_sweep.scenarios())
        rows = client.gather(futures)
    if cluster is not None:
        cluster.close()
    cluster_sweep.write(rows, args.out)


if __name__ == "__main__":
    main()
