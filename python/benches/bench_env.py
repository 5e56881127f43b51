"""Benchmarks of the Gymnasium environments against the plant they wrap, in one run, on this
machine (the figures of docs/guide/python.md):

1. `env.step` of `skidpad/Tracking-v0` (through `gym.make`'s wrappers, and unwrapped) against
   `Sim.step` with a constant command on the same scenario (`ellipse_ice_noisy`).
2. `SkidpadVectorEnv(64)` on 2 threads: the cost per environment step against the cost per row
   of `skidpad.run` on the same scenario.
3. `render_mode="rgb_array"`: a 640 × 480 frame early in a 20 s episode and late in it, a frame
   every 40 steps as a 25 frames/s film takes them (a frame draws only the rows since the last).

    python python/benches/bench_env.py [--repeats N] [--steps N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import skidpad
from skidpad.gym import SkidpadVectorEnv


def sim_step_us(sc: skidpad.Scenario, steps: int) -> float:
    sim = skidpad.Sim(sc, controller="external", command="torque", record=False)
    start = time.perf_counter()
    for _ in range(steps):
        sim.step((0.5, 0.5))
    return (time.perf_counter() - start) / steps * 1e6


def env_step_us(env, steps: int) -> float:
    env.reset(seed=0)
    action = np.full(2, 0.1, dtype=np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    return (time.perf_counter() - start) / steps * 1e6


def run_row_us(sc: skidpad.Scenario, steps: int) -> float:
    """A row of `skidpad.run` over the same first `steps` control periods [µs]."""
    short = sc.with_set({"duration": steps * sc.control_period})
    start = time.perf_counter()
    result = skidpad.run(short, columns=["t"])
    return (time.perf_counter() - start) / len(result) * 1e6


def vector_step_us(n: int, steps: int) -> float:
    """An environment step of a vector env of `n` on 2 threads, over its first `steps` [µs]."""
    venv = SkidpadVectorEnv(n, threads=2)
    venv.reset(seed=0)
    actions = np.full((n, 2), 0.1, dtype=np.float32)
    start = time.perf_counter()
    for _ in range(steps):
        venv.step(actions)
    return (time.perf_counter() - start) / (steps * n) * 1e6


def frame_ms(sc: skidpad.Scenario, frames: int) -> tuple[float, float]:
    """The mean wall time of a frame [ms] over `frames` frames, one every 40 steps, from 1 s
    into the episode and from 19 s."""
    env = gym.make("skidpad/Tracking-v0", scenario=sc, render_mode="rgb_array", render_size=(640, 480))
    env.reset(seed=0)
    env.render()  # opens the renderer
    action = np.zeros(2, dtype=np.float32)
    steps = 0

    def mean_from(step: int) -> float:
        nonlocal steps
        while steps < step:
            env.step(action)
            steps += 1
        spent = 0.0
        for _ in range(frames):
            for _ in range(40):
                env.step(action)
                steps += 1
            start = time.perf_counter()
            env.render()
            spent += time.perf_counter() - start
        return spent / frames * 1e3

    early = mean_from(1000)
    return early, mean_from(19000)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=10000)
    args = parser.parse_args()
    sc = skidpad.Scenario("ellipse_ice_noisy")
    median = lambda f: statistics.median(f() for _ in range(args.repeats))  # noqa: E731
    sim = median(lambda: sim_step_us(sc, args.steps))
    wrapped = median(lambda: env_step_us(gym.make("skidpad/Tracking-v0"), args.steps))
    bare = median(lambda: env_step_us(gym.make("skidpad/Tracking-v0").unwrapped, args.steps))
    row = median(lambda: run_row_us(sc, args.steps))
    vector = median(lambda: vector_step_us(64, args.steps))
    print(f"ellipse_ice_noisy, its first {args.steps} control periods, one a step (median of {args.repeats}):")
    print(f"  Sim.step           {sim:.2f} µs")
    print(f"  env.step           {wrapped:.2f} µs ({wrapped / sim:.2f}× Sim.step; {bare:.2f} µs unwrapped, {bare / sim:.2f}×)")
    print(f"  skidpad.run        {row:.2f} µs a row")
    print(f"  vector env of 64   {vector:.2f} µs an env step on 2 threads ({vector / row:.2f}× a row of skidpad.run)")
    early, late = frame_ms(sc.with_set({"duration": 20.0}), 10)
    print(f"  rgb_array frame    {early:.1f} ms at 1 s into the episode, {late:.1f} ms at 19 s (640 × 480, 10 frames each)")


if __name__ == "__main__":
    main()
