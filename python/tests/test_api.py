"""What a user reads: docstrings with units, the stubs, the parameter table from Rust."""

from __future__ import annotations

import pathlib
import pydoc
import subprocess
import json

import skidpad
from conftest import cli

PACKAGE = pathlib.Path(skidpad.__file__).parent


def test_help_on_step_says_what_the_command_is_on_each_plant():
    text = pydoc.render_doc(skidpad.Sim.step, renderer=pydoc.plaintext)
    for words in ("torques", "N m", "ideal diff-drive", "rapier", "velocities", "m/s", "rad/s", "servo", "command_kind", "Diverged"):
        assert words in text, words


def test_the_stubs_and_the_typed_marker_ship_with_the_package():
    assert (PACKAGE / "py.typed").is_file()
    stub = (PACKAGE / "_skidpad.pyi").read_text()
    for name in ("class Sim", "class Scenario", "class Measurement", "def keys", "def run", "class _Batch", "class Diverged"):
        assert name in stub, name


def test_keys_and_scenarios_come_from_the_cli_table():
    printed = json.loads(subprocess.run([cli(), "keys", "--json", "--robot", "skid_steer"], check=True, capture_output=True, text=True).stdout)
    assert skidpad.keys(robot="skid_steer") == printed
    listed = subprocess.run([cli(), "scenarios"], check=True, capture_output=True, text=True).stdout
    for name in skidpad.scenarios():
        assert name in listed
    assert len(skidpad.scenarios()) == len(listed.strip().splitlines()) - 1  # less the header


def test_a_scenario_reads_its_values_and_writes_its_toml():
    sc = skidpad.Scenario("ellipse_ice", set={"terrain.patches.0.mu": 0.08})
    assert sc["terrain.patches.0.mu"] == 0.08 and sc["dt"] == 0.001
    again = skidpad.Scenario(toml=sc.to_toml())
    assert again["terrain.patches.0.mu"] == 0.08
    assert skidpad.run(again).summary["rms_e_pos_m"] == skidpad.run(sc).summary["rms_e_pos_m"]
    assert sc.kinds == {"robot": "diff_drive", "plant": "rapier", "controller": "geso", "reference": "ellipse"}


def test_a_key_left_at_its_default_reads_as_the_default_and_only_an_unknown_key_raises():
    import pytest

    sc = skidpad.Scenario("ellipse_ice")
    assert sc["controller.rate"] is None  # derived: one control sample a step
    assert sc["controller.gamma"] == 8.0  # the oscillator's, unread here: its default
    assert "controller.rate" in [k["key"] for k in skidpad.keys()]
    with pytest.raises(skidpad.ScenarioError, match="skidpad keys"):
        sc["controller.omega_oo"]


def test_a_switch_of_kind_warns_only_of_keys_the_user_set(recwarn):
    import warnings

    sc = skidpad.Scenario("ellipse_ice")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the built-in's GESO gains leave without a word
        baseline = sc.with_set({"controller.kind": "computed_torque"})
    assert baseline.kinds["controller"] == "computed_torque"
    back = baseline.with_set({"controller.kind": "geso"})
    assert back.to_toml() == sc.to_toml()  # the lesson's GESO again
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sc.with_set({"controller.omega_o": 50.0, "controller.kind": "computed_torque"})
    assert [str(w.message) for w in caught] == [
        "controller.omega_o is set but controller.kind = computed_torque does not use it"
    ]
    sim = skidpad.Sim(sc.with_set({"controller.omega_o": 50.0}))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.set("controller.kind", "computed_torque")
    assert ["controller.omega_o is set" in str(w.message) for w in caught] == [True]


def test_units_follow_the_columns():
    assert len(skidpad.UNITS) == len(skidpad.COLUMNS)
    assert dict(zip(skidpad.COLUMNS, skidpad.UNITS))["tau_right"] == "N m"


def test_run_and_batch_release_the_gil():
    """While a whole run goes on in Rust, Python threads go on too: the GIL is released."""
    import threading

    for work in (lambda: skidpad.run("ellipse_ice"), lambda: skidpad.Batch(["ellipse_ice"] * 2, threads=1).run()):
        done = threading.Event()
        thread = threading.Thread(target=lambda: (work(), done.set()))
        ticks = 0
        thread.start()
        while not done.is_set():
            ticks += 1
        thread.join()
        # Holding the GIL for the whole run would leave this loop a few switch intervals at most.
        assert ticks > 500_000, ticks
