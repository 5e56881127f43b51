"""State that can be saved: `Sim.snapshot()` / `Sim.restore()` give back the whole run, bit for
bit, in memory and across a pickle; `Sim.copy()` is independent."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import skidpad
from conftest import interrupt_child


def _rows(sim: skidpad.Sim, since: int) -> dict:
    return {k: v[since:] for k, v in sim.log().items()}


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)


def _commands(n: int, seed: int, scale: float) -> list:
    rng = np.random.default_rng(seed)
    return [tuple(map(float, scale * rng.uniform(-1, 1, 2))) for _ in range(n)]


CASES = [
    # (scenario, external law, command scale): the ideal plant, rapier with noisy sensors and
    # its own GESO, and rapier with an external law through noisy sensors.
    ("seed000_s0", True, 0.5),
    ("ellipse_ice_noisy", False, None),
    ("ellipse_ice_noisy", True, 2.0),
]


@pytest.mark.parametrize("name, external, scale", CASES)
def test_after_restore_the_same_commands_give_the_same_rows_bit_for_bit(name, external, scale):
    sc = skidpad.Scenario(name, set={"duration": 3.0})
    sim = skidpad.Sim(sc, controller="external" if external else None)
    later = _commands(400, 1, scale) if external else [None] * 400
    step = lambda c: sim.step(c) if external else sim.step()  # noqa: E731
    for c in _commands(300, 0, scale) if external else [None] * 300:
        step(c)
    state = sim.snapshot()
    at, rows_before = sim.t, len(sim.log()["t"])
    first = [step(c) for c in later]
    first_rows = _rows(sim, rows_before)
    # A different future, then back: twice, to show the state survives a restore.
    for attempt in range(2):
        for c in _commands(50, 7 + attempt, scale) if external else [None] * 50:
            step(c)
        sim.restore(state)
        assert sim.t == at and len(sim.log()["t"]) == rows_before
        again = [step(c) for c in later]
        assert again == first, "the measurements, noise included, repeat"
        assert _same(_rows(sim, rows_before), first_rows)
    # And it is the run that never went back.
    straight = skidpad.Sim(sc, controller="external" if external else None)
    for c in (_commands(300, 0, scale) + later) if external else [None] * 700:
        straight.step(c) if external else straight.step()
    assert _same(straight.log(), sim.log())
    assert {k: v for k, v in straight.summary().items() if k != "wall_s"} == {
        k: v for k, v in sim.summary().items() if k != "wall_s"
    }


def test_a_pickled_state_replays_to_the_same_step_with_its_edits():
    sc = skidpad.Scenario("ellipse_ice_noisy", set={"duration": 3.0})
    sim = skidpad.Sim(sc, controller="external")
    for c in _commands(200, 3, 2.0):
        sim.step(c)
    sim.set("terrain.mu", 0.6)  # a live edit, which the bytes carry with its step
    for c in _commands(100, 4, 2.0):
        sim.step(c)
    state = sim.snapshot()
    data = pickle.dumps(state)
    back = pickle.loads(data)
    assert isinstance(back, skidpad.SimState) and back.t == state.t
    later = _commands(300, 5, 2.0)
    rows = len(sim.log()["t"])
    first = [sim.step(c) for c in later]
    first_rows = _rows(sim, rows)
    # Into the same Sim, and into a fresh one of the same scenario.
    for target in (sim, skidpad.Sim(sc, controller="external")):
        target.restore(back)
        assert [target.step(c) for c in later] == first
        assert _same(_rows(target, rows), first_rows)
        assert target.scenario["terrain.mu"] == 0.6
    assert copy.deepcopy(state).t == state.t


def test_a_state_of_another_run_or_version_is_refused_saying_so():
    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice"), controller="external")
    other = skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="external")
    with pytest.raises(skidpad.ScenarioError, match='restore: this state belongs to a Sim of "seed000_s0"'):
        sim.restore(other.snapshot())
    own = skidpad.Sim(skidpad.Scenario("ellipse_ice"))
    with pytest.raises(skidpad.ScenarioError, match="with an external law in torque"):
        own.restore(sim.snapshot())
    data = sim.snapshot().to_bytes().replace(b"skidpad_sim_state = 1", b"skidpad_sim_state = 9")
    with pytest.raises(skidpad.ScenarioError, match=r"another version of skidpad \(state version 9"):
        skidpad.SimState.from_bytes(data)
    with pytest.raises(skidpad.ScenarioError, match="SimState.from_bytes"):
        skidpad.SimState.from_bytes(b"not a state")


def test_a_state_past_the_rows_an_earlier_restore_dropped_is_refused():
    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice"), controller="external")
    early = sim.snapshot()
    for _ in range(10):
        sim.step((0.1, 0.1))
    late = sim.snapshot()
    sim.restore(early)
    with pytest.raises(skidpad.ScenarioError, match="past this Sim.s log"):
        sim.restore(late)
    # Without a log there is nothing to lose: any order works.
    bare = skidpad.Sim(skidpad.Scenario("ellipse_ice"), controller="external", record=False)
    early = bare.snapshot()
    for _ in range(10):
        bare.step((0.1, 0.1))
    late = bare.snapshot()
    bare.restore(early)
    bare.restore(late)
    assert bare.t == late.t


def test_a_copy_is_independent_of_its_original():
    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice_noisy", set={"duration": 2.0}), controller="external")
    for c in _commands(100, 0, 2.0):
        sim.step(c)
    twin = sim.copy()
    assert copy.deepcopy(sim).t == sim.t
    # Different commands on each: neither sees the other's.
    a = [sim.step(c) for c in _commands(50, 1, 2.0)]
    b = [twin.step(c) for c in _commands(50, 2, 2.0)]
    assert a != b
    fresh = sim.copy()
    fresh.restore(sim.snapshot())
    assert len(twin.log()["t"]) == len(sim.log()["t"]) and twin.t == sim.t



def test_ctrl_c_stops_the_replay_of_a_pickled_state():
    """SimState.from_bytes replays the run off the GIL; a SIGINT stops it within milliseconds
    with KeyboardInterrupt, not after the whole replay."""
    child_code = (
        "import time, skidpad\n"
        "sim = skidpad.Sim(skidpad.Scenario('ellipse_ice', set={'duration': 900.0}), record=False)\n"
        "for _ in range(900_000):\n"
        "    sim.step()\n"
        "data = sim.snapshot().to_bytes()\n"
        "start = time.perf_counter()\n"
        "skidpad.SimState.from_bytes(data)\n"
        "print(f'{time.perf_counter() - start:.3f}', flush=True)\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    skidpad.SimState.from_bytes(data)\n"
        "    print('finished', flush=True)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', flush=True)\n"
    )
    (replay,), after, waited = interrupt_child(child_code, delay=0.2)
    replay = float(replay)
    assert after == ["interrupted"], after
    assert replay > 1.0, f"the replay took {replay:.2f} s: too short to interrupt"
    # Measured: 0.04 s after the signal (the child's exit included), of a 2.5 s replay.
    assert waited < 0.5, f"it stopped {waited:.2f} s after the signal; a replay takes {replay:.2f} s"
