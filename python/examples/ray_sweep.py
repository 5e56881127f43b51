"""The sweep of cluster_sweep.py on Ray: one `ray.remote` task per Scenario object.

    python examples/ray_sweep.py [--address ADDRESS] [--out ray_sweep.csv]

Without --address it starts a local Ray of 2 CPUs; on a cluster, start Ray there (`ray start
--head` on one node, `ray start --address HEAD:6379` on the others) and pass --address auto.
The table equals `skidpad sweep`'s (tests/test_examples.py checks it).
"""

from __future__ import annotations

import argparse
import pathlib

import ray

import cluster_sweep


@ray.remote
def run_one(scenario):
    return cluster_sweep.row(scenario)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default=None, help="a running Ray cluster (default: a local one)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("ray_sweep.csv"))
    args = parser.parse_args()
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    rows = ray.get([run_one.remote(s) for s in cluster_sweep.scenarios()])
    ray.shutdown()
    cluster_sweep.write(rows, args.out)


if __name__ == "__main__":
    main()
