"""The examples in python/examples/ run, and say what they claim, so that they cannot rot."""

from __future__ import annotations

import os
import pathlib
import re
import subprocess
import sys

import pytest

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, *args: str, cwd: pathlib.Path) -> str:
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_own_controller_draws_both_errors_and_the_geso_wins_on_ice(tmp_path):
    out = run_example("own_controller.py", "--out", str(tmp_path), cwd=tmp_path)
    found = re.search(r"PD \+ feedforward ([\d.]+) mm, GESO ([\d.]+) mm", out)
    assert found, out
    pd_mm, geso_mm = map(float, found.groups())
    # The figures of docs/guide/python.md (the run is deterministic). The PD law has no integral action: it
    # tracks to millimetres, the GESO to a tenth of that.
    assert pd_mm == pytest.approx(3.99, abs=0.01) and geso_mm == pytest.approx(0.30, abs=0.01)
    png = tmp_path / "own_controller.png"
    from PIL import Image

    with Image.open(png) as image:
        assert image.format == "PNG" and image.size == (1210, 462)
        colours = image.convert("RGB").getcolors(maxcolors=1 << 20)
    assert len(colours) > 200, "a drawn figure, not a blank page"


def test_the_sweep_fills_a_dataframe_and_the_geso_beats_the_baseline_where_ice_allows(tmp_path):
    out = run_example("sweep_pandas.py", "--csv", str(tmp_path / "sweep.csv"), cwd=tmp_path)
    import pandas as pd

    table = pd.read_csv(tmp_path / "sweep.csv")
    assert len(table) == 10 and set(table["controller"]) == {"geso", "computed_torque"}
    rms = table.pivot(index="patch_mu", columns="controller", values="rms_e_pos_mm")
    assert (rms.loc[[0.15, 0.3, 1.0], "geso"] < rms.loc[[0.15, 0.3, 1.0], "computed_torque"] / 5).all()
    # On the deepest ice neither holds the ellipse: grip, not the law, is the limit.
    assert (rms.loc[0.05] > 50).all()
    assert "patch_mu" in out


def test_the_random_agent_runs_its_episodes(tmp_path):
    out = run_example("random_agent.py", "--episodes", "2", cwd=tmp_path)
    episodes = re.findall(r"episode (\d): return (-?[\d.]+) over (\d+) steps", out)
    assert [e[0] for e in episodes] == ["0", "1"]
    assert all(float(r) < 0 and int(n) > 0 for _, r, n in episodes)


def test_the_shooting_mpc_wins_over_its_prior_by_planning_from_restored_snapshots(tmp_path):
    out = run_example("mpc_shooting.py", "--duration", "8", cwd=tmp_path)
    found = re.search(r"shooting MPC ([\d.]+) mm, its prior alone ([\d.]+) mm, GESO ([\d.]+) mm", out)
    assert found, out
    mpc, prior, geso = map(float, found.groups())
    # The figures of docs/guide/python.md (deterministic): over 5–8 s, across the ice. The cause of
    # the gain is the planning: the same law without it (the prior alone) tracks three times worse.
    assert mpc == pytest.approx(1.02, abs=0.01) and prior == pytest.approx(3.06, abs=0.01)
    assert geso == pytest.approx(0.68, abs=0.01)
    assert mpc < prior / 2


def _sweep_table(path) -> dict:
    """A sweep CSV (skidpad sweep's, or an example's) as {mu: {column: value}}; comment lines
    skipped."""
    import csv

    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return {float(r["terrain.patches.0.mu"]): r for r in rows}


def _cli_sweep(tmp_path) -> dict:
    from conftest import cli

    out = tmp_path / "cli.csv"
    subprocess.run(
        [cli(), "sweep", "ellipse_ice", "--vary", "terrain.patches.0.mu=0.05,0.08,0.15,0.3,1.0", "--metric-from", "5", "--out", str(out), "--quiet"],
        check=True,
        capture_output=True,
    )
    return _sweep_table(out)


@pytest.mark.parametrize("engine, module", [("ray_sweep.py", "ray"), ("dask_sweep.py", "distributed")])
def test_a_cluster_sweep_of_scenario_objects_equals_skidpad_sweeps_table(tmp_path, engine, module):
    pytest.importorskip(module)
    run_example(engine, "--out", str(tmp_path / "cluster.csv"), cwd=tmp_path)
    ours, cli_table = _sweep_table(tmp_path / "cluster.csv"), _cli_sweep(tmp_path)
    assert ours.keys() == cli_table.keys() == {0.05, 0.08, 0.15, 0.3, 1.0}
    for mu, row in ours.items():
        for column in ("rms_e_pos", "max_e_pos", "final_e_pos", "saturation_pct", "max_v_omega"):
            assert float(row[column]) == float(cli_table[mu][column]), (mu, column)
        assert row["diverged"].lower() == cli_table[mu]["diverged"].lower()


def test_ray_tune_searches_the_robust_problem_beside_skidpad_tune(tmp_path):
    pytest.importorskip("ray.tune")
    pytest.importorskip("optuna")
    import json

    import skidpad

    out = run_example("ray_tune.py", "--samples", "6", cwd=tmp_path)
    answer = json.loads(out.strip().splitlines()[-1])
    # What Ray Tune reports is what the plant gives at its gains: the worst of the three ice runs.
    base = skidpad.Scenario("ellipse_ice")
    gains = {"controller.omega_o": answer["config"]["omega_o"], "controller.lambda": [answer["config"]["lambda"]] * 2}
    worst = max(
        skidpad.run(base.with_set({**gains, "terrain.patches.0.mu": mu}), metric_from=5.0).summary["rms_e_pos_m"]
        for mu in (0.08, 0.15, 0.3)
    )
    assert worst == answer["ray_tune_m"]
    # Both searches end near the tuning guide's figures (grid optimum 58.14 mm, start 62.21 mm).
    assert 0.055 < answer["skidpad_tune_m"] < 0.0623 and 0.055 < answer["ray_tune_m"] < 0.1
