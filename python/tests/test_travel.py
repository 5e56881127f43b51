"""Objects that travel: every value a worker takes or returns pickles and deep-copies and comes
back equal, and a process pool gives the rows a serial loop gives."""

from __future__ import annotations

import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import skidpad


def _edited() -> skidpad.Scenario:
    # Edits that matter after the trip: a kind switch and a vector the user set.
    return skidpad.Scenario(
        "ellipse_ice", set={"controller.kind": "computed_torque", "controller.lambda": [30.0, 25.0], "duration": 10.0}
    )


@pytest.mark.parametrize("trip", [lambda x: pickle.loads(pickle.dumps(x)), copy.deepcopy, copy.copy])
def test_a_scenario_comes_back_equal_with_its_toml_and_its_edits(trip):
    s = _edited()
    back = trip(s)
    assert back == s and back.to_toml() == s.to_toml() and back.to_state() == s.to_state()
    assert back["controller.lambda"] == [30.0, 25.0]
    # The edits travelled: a later switch back to the GESO warns about the user's key only,
    # exactly as it does on the original.
    import warnings

    def warned(sc):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sc.with_set({"controller.kind": "kanayama"})
        return [str(w.message) for w in caught]

    assert warned(back) == warned(s) and any("controller.lambda" in w for w in warned(s))
    assert back != skidpad.Scenario("ellipse_ice")


def test_a_state_of_another_version_is_refused_with_what_to_pass_instead():
    text = _edited().to_state().replace("skidpad_scenario_state = 1", "skidpad_scenario_state = 7")
    with pytest.raises(skidpad.ScenarioError, match=r"version 7.*to_toml"):
        skidpad.Scenario.from_state(text)


def test_measurements_and_reference_samples_travel_and_compare_by_value():
    m = skidpad.Measurement(0.25, (1.0, -2.0, 0.5), 0.4, -0.1, wheel_rates=(3.0, 2.5), applied_torque=(0.2, -0.3))
    r = skidpad.ReferenceSample(0.25, (1.0, -2.0, 0.5), 0.4, -0.1, v_dot=0.01, omega_dot=-0.02)
    for x in (m, r):
        assert pickle.loads(pickle.dumps(x)) == x and copy.deepcopy(x) == x
    assert skidpad.Measurement(0.25, (1.0, -2.0, 0.5), 0.4, -0.1) != m
    assert pickle.loads(pickle.dumps(m)).applied_torque == (0.2, -0.3)
    # One taken from a live run travels the same way.
    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice"), controller="external")
    live = sim.measurement()
    assert pickle.loads(pickle.dumps(live)) == live
    assert np.array_equal(live.array(), copy.deepcopy(live).array(), equal_nan=True)


def test_errors_travel_with_their_message_and_attributes():
    with pytest.raises(skidpad.ScenarioError) as bad:
        skidpad.Scenario("ellipse_ice", set={"dt": -1.0})
    back = pickle.loads(pickle.dumps(bad.value))
    assert type(back) is skidpad.ScenarioError and back.args == bad.value.args
    sim = skidpad.Sim(skidpad.Scenario("seed000_s0"), controller="external")
    with pytest.raises(skidpad.Diverged) as caught:
        sim.step((1e12, 0.0))
    back = pickle.loads(pickle.dumps(caught.value))
    assert type(back) is skidpad.Diverged and str(back) == str(caught.value)
    assert (back.t, back.quantity, back.value) == (caught.value.t, caught.value.quantity, caught.value.value)


def test_a_run_result_travels_and_compares_equal_nan_and_all():
    result = skidpad.run(skidpad.Scenario("ellipse_ice", set={"duration": 1.0}))
    back = pickle.loads(pickle.dumps(result))
    assert back == result and copy.deepcopy(result) == result
    assert skidpad.run(skidpad.Scenario("ellipse_ice", set={"duration": 0.5})) != result


def _rms(scenario: skidpad.Scenario) -> tuple:
    result = skidpad.run(scenario)
    return result.summary["rms_e_pos_m"], result


def test_a_process_pool_runs_scenario_objects_as_a_serial_loop_does():
    scenarios = [_edited().with_set({"terrain.patches.0.mu": mu}) for mu in (0.05, 0.1, 0.3)]
    serial = [_rms(s) for s in scenarios]
    # spawn: a fresh interpreter, so nothing reaches the workers but what pickles.
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        pooled = pool.map(_rms, scenarios)
    assert pooled == serial
    assert len({rms for rms, _ in serial}) == 3, "the three frictions differ"
