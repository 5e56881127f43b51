"""A sampling model-predictive controller on ellipse_ice, beside skidpad's GESO.

Random shooting with a feedback prior: every `--replan` control samples the controller takes a
`Sim.snapshot()`, tries `--candidates` torque offsets (the PD + feedforward law of
own_controller.py plus a constant offset [N m] per wheel), each from the restored snapshot for
`--horizon` samples, scores each by the measured tracking error over its horizon, restores, and
applies the best offset until the next replan. The rollouts run on the plant itself, ice and
sensor noise included: restored, the noise streams repeat, so each rollout sees the very noise
the run will see. That is a perfect model, the best case of model-predictive control; the
controller still reads only Measurements.

    python examples/mpc_shooting.py [--duration S] [--candidates N] [--horizon H] [--replan K]

prints the RMS position error over t >= metric_from of the MPC, of its prior alone (offset 0)
and of the GESO.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import skidpad
from own_controller import PDFeedforward, run_own


def tracking_error(m: skidpad.Measurement, r: skidpad.ReferenceSample) -> float:
    """The measured position error [m]: what a controller can know of its tracking."""
    return math.hypot(r.pose[0] - m.pose[0], r.pose[1] - m.pose[1])


def rollout(sim: skidpad.Sim, law: PDFeedforward, m: skidpad.Measurement, offset: np.ndarray, samples: int) -> float:
    """Steps `sim` for `samples` control samples under the prior plus `offset`; the summed
    squared measured error [m²]."""
    cost = 0.0
    for _ in range(samples):
        if sim.done:
            break
        r = sim.reference()
        tau = np.clip(np.add(law.control(m, r, sim.period), offset), -law.tau_max, law.tau_max)
        m = sim.step((float(tau[0]), float(tau[1])))
        cost += tracking_error(m, sim.reference()) ** 2
    return cost


def run_mpc(sc: skidpad.Scenario, candidates: int, horizon: int, replan: int, spread: float, seed: int) -> tuple:
    """The whole run under the shooting MPC; (the e_pos column, the t column)."""
    rng = np.random.default_rng(seed)
    law = PDFeedforward(sc)
    sim = skidpad.Sim(sc, controller="external")
    m = sim.reset()
    best = np.zeros(2)
    while not sim.done:
        state = sim.snapshot()
        # The last plan, no offset, and random ones around the last plan.
        tries = [best, np.zeros(2)] + [best + rng.normal(0.0, spread, 2) for _ in range(candidates - 2)]
        costs = []
        for offset in tries:
            costs.append(rollout(sim, law, m, offset, horizon))
            sim.restore(state)
        best = tries[int(np.argmin(costs))]
        rollout(sim, law, m, best, replan)
        m = sim.measurement()
    log = sim.log(["t", "e_pos"])
    return log["e_pos"], log["t"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=25.0, help="simulated time [s]")
    parser.add_argument("--candidates", type=int, default=8, help="offsets tried per replan")
    parser.add_argument("--horizon", type=int, default=100, help="control samples per rollout")
    parser.add_argument("--replan", type=int, default=50, help="control samples between replans")
    parser.add_argument("--spread", type=float, default=0.05, help="std of the random offsets [N m]")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sc = skidpad.Scenario("ellipse_ice", set={"duration": args.duration})
    window_from = sc["metric_from"]

    def rms(e: np.ndarray, t: np.ndarray) -> float:
        return float(np.sqrt(np.mean(e[t >= window_from] ** 2))) * 1000

    mpc = rms(*run_mpc(sc, args.candidates, args.horizon, args.replan, args.spread, args.seed))
    alone = run_own(sc)
    prior = rms(alone["e_pos"], alone["t"])
    geso = skidpad.run(sc, columns=["t", "e_pos"]).columns
    print(
        f"RMS position error over t >= {window_from} s on ellipse_ice ({args.duration} s): "
        f"shooting MPC {mpc:.2f} mm, its prior alone {prior:.2f} mm, GESO {rms(geso['e_pos'], geso['t']):.2f} mm"
    )


if __name__ == "__main__":
    main()
