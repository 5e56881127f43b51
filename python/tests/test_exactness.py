"""The Python front is the same simulation as the CLI, bit for bit (docs/model.md J)."""

from __future__ import annotations

import numpy as np
import pytest

import skidpad
from conftest import assert_bit_identical, cli_csv

# The columns a law writes about itself (its velocity command, observer estimates, flags): an
# external law has none of them, so a replay through it reproduces every other column.
LAW_INTERNALS = {"v_cmd", "omega_cmd", "f_v_hat", "f_omega_hat", "d1_hat", "d2_hat", "d3_hat", "traction_flag", "gamma_used"}

SCENARIOS = [
    # the ideal plant of seed 000 with its GESO, torques
    ("seed000_s0", []),
    # the rapier plant, ice and noisy onboard sensors
    ("ellipse_ice_noisy", ["--duration", "8"]),
    # the skid steer on rapier: its oscillator gives velocities, the servo makes torques
    ("ssmr_rapier_gamma8", ["--duration", "6"]),
    # the slip law (docs/model.md K), with its slip ratios and slip angles
    ("lesson_same_slip", ["--duration", "3"]),
    # the GESO on the skid steer (docs/model.md O): side torques, on rapier and on the ideal plant
    ("ssmr_track_ice", ["--duration", "4"]),
    ("ssmr_track", ["--duration", "4", "--set", "plant.kind=ideal"]),
    # the oscillator on the diff drive (docs/model.md B.9): through the servo, and exact
    ("dd_park", ["--duration", "6"]),
    ("dd_park", ["--duration", "6", "--set", "plant.kind=ideal"]),
]
# The scenarios whose own law gives velocities (through the servo).
VELOCITY_LAWS = {"ssmr_rapier_gamma8", "dd_park"}


def scenario_of(name: str, args: list) -> skidpad.Scenario:
    """The scenario that `skidpad run NAME ARGS` runs (ARGS: --duration S and --set K=V)."""
    pairs = dict(zip(args[::2], args[1::2]))
    sets = {"duration": float(pairs["--duration"])} if "--duration" in pairs else {}
    if "--set" in pairs:
        key, value = pairs["--set"].split("=", 1)
        sets[key] = value
    return skidpad.Scenario(name, set=sets)


@pytest.mark.parametrize("name,args", SCENARIOS)
def test_sim_and_run_give_every_column_of_the_cli_bit_for_bit(tmp_path, name, args):
    expected = cli_csv(tmp_path, name, *args)
    sc = scenario_of(name, args)
    sim = skidpad.Sim(sc)
    sim.reset()
    while not sim.done:
        sim.step()
    log = sim.log()
    result = skidpad.run(sc)
    assert list(log) == list(skidpad.COLUMNS) == list(expected)
    assert {"slip_ratio_1", "tan_alpha_4"} <= set(skidpad.COLUMNS)
    for column in skidpad.COLUMNS:
        assert_bit_identical(log[column], expected[column], f"Sim {name} {column}")
        assert_bit_identical(result[column], expected[column], f"run {name} {column}")


def own_run(sc: skidpad.Scenario):
    """The scenario run by its own law, and the command the law gave at each control sample."""
    own = skidpad.Sim(sc)
    commands = []
    while not own.done:
        own.step()
        commands.append(own.command)
    return own, commands


@pytest.mark.parametrize("name,args", SCENARIOS)
def test_the_commands_of_a_run_fed_back_reproduce_its_rows(tmp_path, name, args):
    expected = cli_csv(tmp_path, name, *args)
    sc = scenario_of(name, args)
    _, commands = own_run(sc)
    replay = skidpad.Sim(sc, controller="external")
    assert replay.command_kind == ("velocity" if name in VELOCITY_LAWS else "torque")
    for command in commands:
        replay.step(command)
    assert replay.done
    log = replay.log()
    for column in skidpad.COLUMNS:
        if column not in LAW_INTERNALS:
            assert_bit_identical(log[column], expected[column], f"replay {name} {column}")


def test_a_replay_that_changes_a_command_changes_the_rows():
    """The replay is not a copy of the run's rows: one command off changes the plant."""
    sc = skidpad.Scenario("seed000_s0", set={"duration": 2.0})
    own, commands = own_run(sc)
    replay = skidpad.Sim(sc, controller="external")
    for k, (a, b) in enumerate(commands):
        replay.step((a + 1.0, b) if k == 500 else (a, b))
    x_own, x_replay = own.log()["x"], replay.log()["x"]
    assert np.array_equal(x_own[:501], x_replay[:501])
    assert not np.array_equal(x_own[502:], x_replay[502:])


def test_every_and_columns_thin_the_table_as_the_cli_does(tmp_path):
    expected = cli_csv(tmp_path, "seed000_s0", "--every", "7", "--columns", "t,e_pos,tau_right")
    result = skidpad.run("seed000_s0", columns=["t", "e_pos", "tau_right"], every=7)
    assert list(result.columns) == ["t", "e_pos", "tau_right"]
    for column in expected:
        assert_bit_identical(result[column], expected[column], column)


def test_the_summary_is_the_clis_json(tmp_path):
    import json
    import subprocess

    from conftest import cli

    printed = json.loads(subprocess.run([cli(), "run", "seed000_s0", "--json"], check=True, capture_output=True, text=True).stdout)
    summary = skidpad.run("seed000_s0").summary
    for key in ("rms_e_pos_m", "max_e_pos_m", "final_e_pos_m", "saturation_percent", "rows", "simulated_s"):
        assert summary[key] == printed[key], key
    assert set(summary) <= set(printed)


def test_to_pandas_has_the_columns():
    pd = pytest.importorskip("pandas")
    frame = skidpad.run("seed000_s0", columns=["t", "e_pos"], every=100).to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == ["t", "e_pos"] and frame["t"].iloc[-1] == 20.0
