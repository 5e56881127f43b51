"""Ray Tune, with its Optuna search, on the robust tuning problem of docs/guide/tuning.md
(problem 2): the GESO's ω_o and λ on ellipse_ice, scored by the worst RMS position error over
t >= 5 s across ice μ ∈ {0.08, 0.15, 0.3}. It prints its answer beside `skidpad tune`'s on the
same box and budget.

    python examples/ray_tune.py [--samples N] [--address ADDRESS]

Without --address it starts a local Ray of 2 CPUs (see ray_sweep.py for a cluster).
`skidpad tune` is the lighter tool on one machine: this shows the same objective inside a Ray
Tune search, for those who already run their studies there.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import tempfile

import optuna
import ray
from ray import tune
from ray.tune.search.optuna import OptunaSearch

import skidpad

ICE = [0.08, 0.15, 0.3]
BOX = {"controller.omega_o": (5.0, 300.0), "controller.lambda": (2.0, 100.0)}


def worst_rms(config: dict) -> dict:
    """The objective of one candidate: the largest RMS e_pos over the ice values [m]."""
    base = skidpad.Scenario("ellipse_ice")
    gains = {"controller.omega_o": config["omega_o"], "controller.lambda": [config["lambda"]] * 2}
    worst = 0.0
    for mu in ICE:
        summary = skidpad.run(base.with_set({**gains, "terrain.patches.0.mu": mu}), columns=["t"], metric_from=5.0).summary
        rms = summary["rms_e_pos_m"] if summary["diverged"] is None else math.inf
        worst = max(worst, rms)
    return {"worst_rms_e_pos": worst}


def skidpad_tune(samples: int) -> float:
    """`skidpad tune`'s answer on the same problem [m]."""
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "tuned.toml"
        args = [os.environ.get("SKIDPAD_BIN", "skidpad"), "tune", "ellipse_ice", "--metric-from", "5", "--aggregate", "max", "--budget", str(samples)]
        for key, (lo, hi) in BOX.items():
            args += ["--param", f"{key}={lo}:{hi}:log"]
        args += ["--over", "terrain.patches.0.mu=" + ",".join(map(str, ICE)), "--out", str(out), "--quiet"]
        done = subprocess.run(args, capture_output=True, text=True, check=True)
        best = [line for line in done.stdout.splitlines() if line.strip().startswith("best")]
        return float(best[0].rsplit(":", 1)[1].split()[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=60, help="candidates for each search")
    parser.add_argument("--address", default=None, help="a running Ray cluster (default: a local one)")
    args = parser.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    space = {
        "omega_o": tune.loguniform(*BOX["controller.omega_o"]),
        "lambda": tune.loguniform(*BOX["controller.lambda"]),
    }
    search = OptunaSearch(metric="worst_rms_e_pos", mode="min", seed=0)
    tuner = tune.Tuner(
        worst_rms,
        param_space=space,
        tune_config=tune.TuneConfig(search_alg=search, num_samples=args.samples, max_concurrent_trials=2),
        run_config=tune.RunConfig(verbose=0, storage_path=tempfile.mkdtemp(prefix="skidpad-ray-")),
    )
    best = tuner.fit().get_best_result(metric="worst_rms_e_pos", mode="min")
    ray.shutdown()
    ours = skidpad_tune(args.samples)
    answer = {"ray_tune_m": best.metrics["worst_rms_e_pos"], "skidpad_tune_m": ours, "config": best.config}
    print(
        f"worst RMS e_pos over ice μ {ICE}: Ray Tune + Optuna {answer['ray_tune_m'] * 1000:.2f} mm at "
        f"ω_o = {best.config['omega_o']:.1f} rad/s, λ = {best.config['lambda']:.1f} 1/s; "
        f"skidpad tune {ours * 1000:.2f} mm ({args.samples} candidates each)"
    )
    print(json.dumps(answer))


if __name__ == "__main__":
    main()
