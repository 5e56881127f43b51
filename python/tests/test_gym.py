"""The Gymnasium environments: check_env without warnings, noise that follows the seed, and a
vector env over Batch."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skidpad  # noqa: F401 - registers the environments
from skidpad.gym import SkidpadVectorEnv


@pytest.mark.parametrize("env_id", ["skidpad/Tracking-v0", "skidpad/Regulation-v0"])
def test_check_env_passes_without_warnings(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)


def episode(env, seed, steps=400):
    obs, info = env.reset(seed=seed)
    trace = [obs]
    for k in range(steps):
        action = np.array([0.2 * np.sin(k / 50), 0.2 * np.cos(k / 40)], dtype=np.float32)
        obs, reward, terminated, truncated, _ = env.step(action)
        trace.append(obs)
        if terminated or truncated:
            break
    return np.array(trace), info


@pytest.mark.parametrize("env_id", ["skidpad/Tracking-v0", "skidpad/Regulation-v0"])
def test_the_noise_follows_the_seed(env_id):
    env = gym.make(env_id)
    a, info_a = episode(env, seed=3)
    b, info_b = episode(env, seed=3)
    c, info_c = episode(env, seed=4)
    assert info_a == info_b and info_a != info_c
    assert np.array_equal(a, b), "the same seed gives the same episode"
    assert not np.array_equal(a, c), "another seed gives other noise"


def test_the_noise_is_the_only_thing_the_seed_changes():
    """Without sensor noise two seeds give the same episode: the seed acts through the noise."""
    quiet = skidpad.Scenario("ellipse_ice_noisy", set={"sensors.kind": "ideal"})
    env = gym.make("skidpad/Tracking-v0", scenario=quiet)
    a, _ = episode(env, seed=3)
    c, _ = episode(env, seed=4)
    assert np.array_equal(a, c)


def test_the_reward_is_the_documented_error_cost():
    env = gym.make("skidpad/Tracking-v0", torque_cost=0.0, theta_weight=0.0)
    env.reset(seed=0)
    _, reward, *_ = env.step(np.zeros(2, dtype=np.float32))
    sim = env.unwrapped._sim
    e_pos = sim.row()["e_pos"]
    assert reward == pytest.approx(-(e_pos**2) * sim.period, rel=1e-12)


def test_leaving_the_error_limit_terminates():
    env = gym.make("skidpad/Tracking-v0", error_limit=0.05)
    env.reset(seed=0)
    for _ in range(5000):
        _, _, terminated, truncated, _ = env.step(np.array([1.0, -1.0], dtype=np.float32))
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert env.unwrapped._sim.row()["e_pos"] > 0.05


def test_the_vector_env_steps_a_batch_and_resets_what_ended():
    envs = SkidpadVectorEnv(3, threads=2, error_limit=0.05)
    obs, _ = envs.reset(seed=1)
    assert obs.shape == (3, 9) and obs.dtype == np.float32
    single = gym.make("skidpad/Tracking-v0", error_limit=0.05)
    ended_at = None
    for k in range(4000):
        actions = np.tile([1.0, -1.0], (3, 1)).astype(np.float32)
        obs, rewards, terminated, truncated, _ = envs.step(actions)
        assert rewards.shape == (3,)
        if terminated.any():
            ended_at = k
            break
    assert ended_at is not None
    obs, rewards, terminated, truncated, _ = envs.step(np.zeros((3, 2), dtype=np.float32))
    assert (rewards[terminated] == 0).all()
    assert not terminated.any(), "the ended envs were reset, not stepped"
    single.close()
