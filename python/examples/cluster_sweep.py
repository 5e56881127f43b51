"""What the cluster examples share: the sweep of docs/guide/sweeps.md (the ice patch's μ on
ellipse_ice, metrics from t = 5 s) as Scenario objects, one run's row of `skidpad sweep`'s
table, and the table as a CSV with `skidpad sweep`'s columns.

    skidpad sweep ellipse_ice --vary terrain.patches.0.mu=0.05,0.08,0.15,0.3,1.0 --metric-from 5

gives the same numbers; ray_sweep.py and dask_sweep.py run it on a cluster.
"""

from __future__ import annotations

import csv
import pathlib

import skidpad

#: The swept key and its values.
KEY = "terrain.patches.0.mu"
VALUES = [0.05, 0.08, 0.15, 0.3, 1.0]
#: The error metrics count from this time on [s].
METRIC_FROM = 5.0
#: `skidpad sweep`'s metric columns, and the summary fields they come from.
METRICS = {
    "rms_e_pos": "rms_e_pos_m",
    "max_e_pos": "max_e_pos_m",
    "final_e_pos": "final_e_pos_m",
    "saturation_pct": "saturation_percent",
    "max_v_omega": "max_velocity_product_m_s2",
}


def scenarios() -> list:
    """One Scenario object per grid point: what travels to the workers."""
    base = skidpad.Scenario("ellipse_ice")
    return [base.with_set({KEY: mu}) for mu in VALUES]


def row(scenario: skidpad.Scenario) -> dict:
    """One run's metrics, as `skidpad sweep` writes them."""
    summary = skidpad.run(scenario, columns=["t"], metric_from=METRIC_FROM).summary
    out = {KEY: scenario[KEY]}
    out.update({column: summary[field] for column, field in METRICS.items()})
    out["diverged"] = summary["diverged"] is not None
    return out


def write(rows: list, path: pathlib.Path) -> None:
    """The table as a CSV, in the grid's order, and a line per run on stdout."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    for r in rows:
        print(f"{KEY} = {r[KEY]}: RMS e_pos {r['rms_e_pos'] * 1000:.3f} mm")
    print(f"wrote {path}")
