"""Bad input gets a clear Python exception with the CLI's message, never a PanicException or a
crash; a divergence raises skidpad.Diverged with its time and quantity."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skidpad
from conftest import cli, interrupt_child

# What a bad call may raise: our errors and Python's own argument errors. Never InternalError
# (a Rust panic) or pyo3's PanicException (a BaseException, which `except Exception` misses).
ALLOWED = (skidpad.ScenarioError, TypeError, ValueError, OverflowError, KeyError, IndexError, RuntimeError)


def call_safely(f, *args, **kwargs):
    """Calls f; a refusal must be one of ALLOWED and must not be InternalError."""
    try:
        return f(*args, **kwargs)
    except skidpad.InternalError as e:  # a Rust panic caught at the boundary
        pytest.fail(f"internal error (a panic) from {f.__name__}{args}: {e}")
    except ALLOWED:
        return None
    except BaseException as e:  # PanicException and anything else
        pytest.fail(f"{type(e).__name__} from {f.__name__}{args} {kwargs}: {e}")


def test_a_bad_value_raises_scenario_error_with_the_clis_message():
    with pytest.raises(skidpad.ScenarioError) as caught:
        skidpad.Scenario("ellipse_ice", set={"terrain.mu": -1})
    cli_message = subprocess.run([cli(), "run", "ellipse_ice", "--set", "terrain.mu=-1"], capture_output=True, text=True)
    assert cli_message.returncode == 2
    assert str(caught.value) in cli_message.stderr
    assert "terrain.mu" in str(caught.value) and "allowed [0, 3]" in str(caught.value)
    assert isinstance(caught.value, ValueError)


@pytest.mark.parametrize(
    "args,kwargs,words",
    [
        (("no_such_scenario",), {}, "built-ins:"),
        (("ellipse_ice",), {"set": {"controller.omega_oo": 3.0}}, "controller.omega_oo"),
        (("ellipse_ice",), {"set": {"dt": "fast"}}, "dt"),
        (("ellipse_ice",), {"set": {"dt": float("nan")}}, "dt"),
        (("ellipse_ice",), {"set": {"robot.kind": "tank"}}, "robot.kind"),
        (("ellipse_ice",), {"set": {"a=b": 1}}, "dotted path"),
        ((), {"toml": "dt = [1, 2"}, "toml"),
        (("ellipse_ice",), {"toml": "dt = 0.001"}, "not both"),
    ],
)
def test_each_bad_scenario_names_its_key(args, kwargs, words):
    with pytest.raises(skidpad.ScenarioError) as caught:
        skidpad.Scenario(*args, **kwargs)
    assert words in str(caught.value)


def test_a_diverging_run_raises_diverged_with_time_and_quantity():
    sim = skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="external")
    for _ in range(10):
        sim.step((1.0, 1.0))
    with pytest.raises(skidpad.Diverged) as caught:
        sim.step((1e12, 0.0))
    e = caught.value
    assert e.quantity == "tau_right" and e.value == 1e12 and math.isclose(e.t, 0.01)
    assert isinstance(e, RuntimeError)
    assert sim.done and len(sim.log()["t"]) == 10, "the rows before it stay"
    with pytest.raises(skidpad.Diverged):
        sim.step((0.0, 0.0))


def test_a_diverging_whole_run_keeps_its_rows_in_the_exception():
    sets = {"controller.kind": "open_loop", "controller.value": [1e5, 1e5], "robot.tau_max": 1e5, "duration": 1.0}
    sc = skidpad.Scenario("seed000_s1", set=sets)
    args = [a for k, v in sets.items() for a in ("--set", f"{k}={v}")]
    printed = subprocess.run([cli(), "run", "seed000_s1", *args], capture_output=True, text=True)
    assert printed.returncode == 1 and "diverged at t =" in printed.stderr
    with pytest.raises(skidpad.Diverged) as caught:
        skidpad.run(sc)
    e = caught.value
    assert str(e) in printed.stderr
    assert e.result.summary["diverged"] == str(e)
    assert e.quantity == "v" and abs(e.value) > 1000
    assert e.result["t"][-1] <= e.t and len(e.result) == 30


def test_a_live_edit_that_needs_a_reset_is_refused_and_a_live_one_acts():
    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice"))
    with pytest.raises(skidpad.ScenarioError, match="not a live edit"):
        sim.set("robot.mc", 40.0)
    with pytest.raises(skidpad.ScenarioError, match="out of range"):
        sim.set("terrain.mu", 9.0)
    sim.set("terrain.mu", 0.3)
    assert sim.scenario["terrain.mu"] == 0.3


def test_the_ideal_diff_drive_applies_a_velocity_command_exactly():
    # docs/model.md B.9: the wheels turn at the commanded rates; with no injection the robot
    # drives the unicycle, here straight at 0.5 m/s for 1 s.
    sc = skidpad.Scenario(
        "seed000_s0", set={"initial.pose": [0.0, 0.0, 0.0], "disturbance.enabled": False}
    )
    sim = skidpad.Sim(sc, controller="external", command="velocity")
    assert sim.command_kind == "velocity"
    steps = round(1.0 / sc["dt"])
    for _ in range(steps):
        sim.step((0.5, 0.0))
    truth = sim.truth()
    assert truth["v"] == 0.5 and truth["omega"] == 0.0
    assert abs(truth["pose"][0] - 0.5) < 1e-12 and truth["pose"][1] == 0.0


def test_step_refuses_what_it_cannot_take():
    own = skidpad.Sim(skidpad.Scenario("seed000_s0"))
    with pytest.raises(TypeError, match="own controller"):
        own.step((1.0, 2.0))
    ext = skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="external")
    for bad in [None, (1.0,), (1.0, 2.0, 3.0), "ab", {"a": 1}]:
        with pytest.raises(TypeError):
            ext.step(bad) if bad is not None else ext.step()
    with pytest.raises(skidpad.ScenarioError, match="allowed"):
        skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="mine")
    with pytest.raises(skidpad.ScenarioError, match='command="speed": allowed "torque" or "velocity"'):
        skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="external", command="speed")


SCENARIO_NAMES = st.sampled_from(skidpad.scenarios() + ["", "nope", "/", "builtin:", "builtin:x"])
KEYS = st.sampled_from([k["key"] for k in skidpad.keys()] + ["", ".", "a..b", "terrain.patches.9.mu", "controller.k.7", "x" * 300])
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.booleans(),
    st.text(max_size=20),
    st.lists(st.floats(), max_size=4),
    st.none(),
)


@pytest.mark.filterwarnings("ignore:.*does not use it:UserWarning")  # fuzzed gains of other kinds
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=SCENARIO_NAMES, key=KEYS, value=VALUES)
def test_fuzzed_scenarios_and_edits_never_panic(name, key, value):
    sc = call_safely(skidpad.Scenario, name, set={key: value})
    base = call_safely(skidpad.Scenario, name)
    if base is not None:
        call_safely(base.__getitem__, key)
        sim = call_safely(skidpad.Sim, base.with_set({"duration": 0.05}))
        if sim is not None:
            call_safely(sim.set, key, value)
            call_safely(sim.step)
    if sc is not None:
        call_safely(lambda: skidpad.run(sc.with_set({"duration": 0.02})))


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_fuzzed_toml_text_never_panics(text):
    call_safely(skidpad.Scenario, toml=text)


@settings(max_examples=200, deadline=None)
@given(
    command=st.one_of(
        st.tuples(st.floats(allow_nan=True, allow_infinity=True), st.floats(allow_nan=True, allow_infinity=True)),
        st.lists(st.floats(), max_size=3),
        st.text(max_size=3),
    ),
    columns=st.one_of(st.none(), st.lists(st.sampled_from(list(skidpad.COLUMNS) + ["zz", ""]), max_size=3)),
    every=st.integers(min_value=-3, max_value=5),
)
def test_fuzzed_commands_columns_and_batches_never_panic(command, columns, every):
    sc = skidpad.Scenario("seed000_s0", set={"duration": 0.01})
    sim = skidpad.Sim(sc, controller="external")
    for _ in range(3):
        call_safely(sim.step, command)
    call_safely(sim.log, columns)
    call_safely(skidpad.run, sc, columns, every)
    batch = skidpad.Batch([sc, sc], controller="external", threads=2)
    call_safely(batch.step, np.asarray([command, command], dtype=object))
    call_safely(batch.step, np.zeros((3, 2)))
    call_safely(batch.rows, columns or [])


def test_bad_keys_queries_and_batches_name_the_problem():
    with pytest.raises(skidpad.ScenarioError, match="robot: unknown kind"):
        skidpad.keys(robot="tank")
    with pytest.raises(ValueError, match="at least one"):
        skidpad.Batch([])
    with pytest.raises(ValueError, match="threads"):
        skidpad.Batch("seed000_s0", threads=0)
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        skidpad.Batch(["seed000_s0", "seed000_s1"], controller="external").step(np.zeros((2, 3)))


def interrupted(call):
    """Runs ``call`` (Python source that raises KeyboardInterrupt as ``e``) on 600 s of
    ellipse_ice in a child, sends SIGINT a second in, and returns how long the child took to
    stop and, for each RunResult the child prints from its handler, (rows, last t, summary's
    rows)."""
    child_code = (
        "import skidpad\n"
        "sc = skidpad.Scenario('ellipse_ice', set={'duration': 600.0})\n"
        "def show(r):\n"
        "    print(f'stopped {len(r)} {r[\"t\"][-1]} {r.summary[\"rows\"]}', flush=True)\n"
        "print('ready', flush=True)\n"
        "try:\n"
        f"    {call.strip()}\n"
        "except KeyboardInterrupt as e:\n"
        "    for r in getattr(e, 'results', None) or [e.result]:\n"
        "        show(r)\n"
    )
    _, lines, waited = interrupt_child(child_code, delay=1.0, timeout=30)
    runs = []
    for line in lines:
        words = line.split()
        assert words[0] == "stopped", lines
        runs.append((int(words[1]), float(words[2]), int(words[3])))
    return waited, runs


def test_ctrl_c_stops_a_long_run_and_keeps_its_rows():
    """SIGINT during skidpad.run stops it within milliseconds, as a KeyboardInterrupt that
    carries the rows so far, and never loses them."""
    waited, runs = interrupted("skidpad.run(sc, columns=['t', 'e_pos'])")
    assert len(runs) == 1, runs
    rows, last_t, summary_rows = runs[0]
    assert rows == summary_rows > 100, "the rows up to the signal are kept"
    assert 0.0 < last_t < 600.0, "it stopped before its end"
    assert waited < 5.0, f"it took {waited:.1f} s to stop"


def test_ctrl_c_stops_a_batch_run_and_keeps_every_runs_rows():
    """SIGINT during Batch.run (its runs on Rust threads, not Python's main thread) stops every
    run within milliseconds, as a KeyboardInterrupt whose .results keeps each run's rows."""
    waited, runs = interrupted(
        "skidpad.Batch(sc, vary=[{'sensors.seed': 1}, {'sensors.seed': 2}], threads=2).run()"
    )
    assert len(runs) == 2, runs
    for rows, last_t, summary_rows in runs:
        assert rows == summary_rows > 100, "each run keeps its rows up to the signal"
        assert 0.0 < last_t < 600.0, "it stopped before its end"
    assert waited < 5.0, f"it took {waited:.1f} s to stop"
