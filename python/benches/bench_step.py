"""Benchmarks of the Python front (docs/model.md J.5), in one run each, on this machine:

1. The cost of a step driven from Python: `skidpad.run` of ellipse_ice (the whole loop in Rust)
   against a Python loop over `Sim.step` with a constant external command, on the same scenario.
2. `Batch` throughput: 8 runs of ellipse_ice on 1 thread and on 2.
3. `Sim.snapshot()` + `Sim.restore()` of an ellipse_ice Sim 2 s into its run (the issue asks at
   most 20 µs together).

    python python/benches/bench_step.py [--repeats N]

Prints the medians; the README quotes them with the date.
"""

from __future__ import annotations

import argparse
import statistics
import time

import skidpad


def rust_step_us(sc: skidpad.Scenario) -> float:
    """Wall time of one step of `skidpad.run` [µs] (one column kept, so as little logging as the
    Python loop)."""
    start = time.perf_counter()
    result = skidpad.run(sc, columns=["t"])
    return (time.perf_counter() - start) / len(result) * 1e6


def python_step_us(sc: skidpad.Scenario) -> float:
    """Wall time of one step of a Python loop with a constant command [µs]."""
    sim = skidpad.Sim(sc, controller="external", record=False)
    command = (1.0, 1.0)
    steps = 0
    start = time.perf_counter()
    while not sim.done:
        sim.step(command)
        steps += 1
    return (time.perf_counter() - start) / steps * 1e6


def batch_seconds(sc: skidpad.Scenario, threads: int) -> float:
    batch = skidpad.Batch([sc] * 8, threads=threads)
    start = time.perf_counter()
    batch.run()
    return time.perf_counter() - start


def snapshot_restore_us(sc: skidpad.Scenario, pairs: int = 4000) -> float:
    """Wall time of one snapshot and one restore of it [µs], with the log on."""
    sim = skidpad.Sim(sc, controller="external")
    for _ in range(2000):
        sim.step((1.0, 1.0))
    start = time.perf_counter()
    for _ in range(pairs):
        sim.restore(sim.snapshot())
    return (time.perf_counter() - start) / pairs * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    sc = skidpad.Scenario("ellipse_ice")
    rust = statistics.median(rust_step_us(sc) for _ in range(args.repeats))
    python = statistics.median(python_step_us(sc) for _ in range(args.repeats))
    print(f"ellipse_ice, dt = {sc.dt} s, one command per step:")
    print(f"  skidpad.run      {rust:.3f} µs a step")
    print(f"  Python loop      {python:.3f} µs a step")
    print(f"  Python's cost    {python - rust:.3f} µs a step (J.5 asks at most 1.5)")
    one = statistics.median(batch_seconds(sc, 1) for _ in range(max(1, args.repeats // 2)))
    two = statistics.median(batch_seconds(sc, 2) for _ in range(max(1, args.repeats // 2)))
    pair = statistics.median(snapshot_restore_us(sc) for _ in range(args.repeats))
    print(f"snapshot + restore {pair:.1f} µs (at most 20 asked)")
    print(f"Batch of 8 ellipse_ice runs: {one:.2f} s on 1 thread, {two:.2f} s on 2: {one / two:.2f}× (J.5 asks at least 1.7×)")


if __name__ == "__main__":
    main()
