"""Batch runs N simulations on Rust threads, each bit-identical to the same run alone."""

from __future__ import annotations

import numpy as np
import pytest

import skidpad
from conftest import assert_bit_identical

MUS = [0.05, 0.08, 0.15, 0.3]


def scenarios():
    base = skidpad.Scenario("ellipse_ice_noisy", set={"duration": 3.0})
    return [base.with_set({"terrain.patches.0.mu": mu, "sensors.seed": k}) for k, mu in enumerate(MUS)]


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_run_is_bit_identical_to_serial_runs(threads):
    runs = scenarios()
    serial = [skidpad.run(sc) for sc in runs]
    batch = skidpad.Batch(runs, threads=threads)
    assert batch.threads == threads
    together = batch.run()
    for alone, with_others, mu in zip(serial, together, MUS):
        for column in skidpad.COLUMNS:
            assert_bit_identical(with_others[column], alone[column], f"mu {mu} {column}")
    rms = [r.summary["rms_e_pos_m"] for r in together]
    assert len(set(rms)) == len(rms), "the runs differ: the batch did not run one scenario N times"


@pytest.mark.parametrize("threads", [1, 2])
def test_external_batch_steps_are_bit_identical_to_serial_sims(threads):
    runs = scenarios()
    batch = skidpad.Batch(runs, controller="external", threads=threads)
    sims = [skidpad.Sim(sc, controller="external") for sc in runs]
    m = batch.reset()
    assert m.shape == (len(runs), len(skidpad.MEASUREMENT_FIELDS))
    rng = np.random.default_rng(7)
    for _ in range(300):
        u = rng.uniform(-20.0, 20.0, size=(len(runs), 2))
        m = batch.step(u)
        alone = np.array([sim.step(tuple(row)).array() for sim, row in zip(sims, u)])
        assert_bit_identical(m.ravel(), alone.ravel(), "measurements")
    rows = batch.rows(["x", "e_pos"])
    assert_bit_identical(rows[:, 0], np.array([s.row()["x"] for s in sims]), "x")
    r = batch.reference()
    assert_bit_identical(r.ravel(), np.array([s.reference().array() for s in sims]).ravel(), "reference")


def test_vary_makes_one_run_per_override_set_and_done_follows_each_run():
    batch = skidpad.Batch("seed000_s0", vary=[{"duration": 0.5}, {"duration": 1.0}])
    assert len(batch) == 2
    while not batch.done.all():
        batch.step()
        if batch.t[0] > 0.5:
            assert batch.done[0] and not batch.done[1] or batch.t[1] > 1.0
    assert np.allclose(batch.t, [0.501, 1.001])
    assert batch.diverged == [None, None]


def test_a_batch_of_the_new_pairs_matches_serial_runs():
    # The GESO on the skid steer (docs/model.md O) and the oscillator on the diff drive (B.9),
    # each on both plants, in one batch.
    runs = [
        skidpad.Scenario("ssmr_track", set={"duration": 3.0}),
        skidpad.Scenario("ssmr_track", set={"duration": 3.0, "plant.kind": "ideal"}),
        skidpad.Scenario("dd_park", set={"duration": 3.0}),
        skidpad.Scenario("dd_park", set={"duration": 3.0, "plant.kind": "ideal"}),
    ]
    together = skidpad.Batch(runs, threads=2).run()
    for sc, with_others in zip(runs, together):
        alone = skidpad.run(sc)
        for column in skidpad.COLUMNS:
            assert_bit_identical(with_others[column], alone[column], f"{sc.name} {column}")
