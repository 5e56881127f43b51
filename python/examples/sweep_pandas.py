"""A sweep into a pandas DataFrame: the GESO against the computed-torque baseline across the ice
patch's friction, every run on Rust threads through skidpad.Batch.

    python examples/sweep_pandas.py [--csv FILE]

prints one row per (controller, μ) with the RMS and max position errors [mm] over t ≥ 5 s.
"""

from __future__ import annotations

import argparse
import itertools
import pathlib

import pandas as pd

import skidpad

MUS = [0.05, 0.08, 0.15, 0.3, 1.0]
CONTROLLERS = ["geso", "computed_torque"]


def sweep() -> pd.DataFrame:
    """One run per (controller, μ of the patch) of ellipse_ice, in a table."""
    base = skidpad.Scenario("ellipse_ice")
    grid = list(itertools.product(CONTROLLERS, MUS))
    batch = skidpad.Batch(base, vary=[{"controller.kind": kind, "terrain.patches.0.mu": mu} for kind, mu in grid])
    rows = []
    for (kind, mu), result in zip(grid, batch.run()):
        s = result.summary
        rows.append(
            {
                "controller": kind,
                "patch_mu": mu,
                "rms_e_pos_mm": s["rms_e_pos_m"] * 1e3,
                "max_e_pos_mm": s["max_e_pos_m"] * 1e3,
                "saturation_percent": s["saturation_percent"],
                "diverged": s["diverged"],
            }
        )
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--csv", type=pathlib.Path, help="also write the table here")
    args = parser.parse_args()
    table = sweep()
    print(table.pivot(index="patch_mu", columns="controller", values="rms_e_pos_mm").round(3).to_string())
    if args.csv:
        table.to_csv(args.csv, index=False)
        print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
