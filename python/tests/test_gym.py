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


@pytest.mark.parametrize("env_id", ["skidpad/Tracking-v0", "skidpad/Regulation-v0", "skidpad/SkidSteerTracking-v0"])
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


@pytest.mark.parametrize("env_id", ["skidpad/Tracking-v0", "skidpad/Regulation-v0", "skidpad/SkidSteerTracking-v0"])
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


def test_rgb_array_frames_are_what_skidpad_shot_draws(tmp_path):
    # The same run drawn both ways: the scenario's own GESO stepped from Python to the rows at
    # t = 1 s and 2 s, against `skidpad shot --at 1` and `--at 2`, compared as the screenshot
    # tests compare. The second frame catches up the session the first drew, with the rows since.
    import subprocess

    from PIL import Image

    from conftest import cli
    from skidpad import _skidpad

    sim = skidpad.Sim(skidpad.Scenario("ellipse_ice"))
    frames = _skidpad._Frames()
    for at in (1, 2):
        while sim.row() is None or sim.row()["t"] < at - 1e-9:
            sim.step()
            frames.keep(sim)
        for plots, flag in ((False, ["--no-ui"]), (True, [])):
            frame = frames.render(sim, 640, 480, plots)
            assert frame.shape == (480, 640, 3) and frame.dtype == np.uint8
            Image.fromarray(frame).save(tmp_path / "python.png")
            shot = [cli(), "shot", "ellipse_ice", "--at", str(at), "--size", "640x480", "--out", str(tmp_path / "cli.png"), *flag]
            subprocess.run(shot, check=True, capture_output=True)
            compared = subprocess.run([cli(), "compare", str(tmp_path / "python.png"), "--expect", str(tmp_path / "cli.png")], capture_output=True, text=True)
            assert compared.returncode == 0, f"t = {at} s, plots {plots}: " + compared.stdout + compared.stderr


def test_the_env_renders_its_episode_and_refuses_other_modes():
    env = gym.make("skidpad/Tracking-v0", render_mode="rgb_array", render_size=(320, 240))
    env.reset(seed=0)
    first = env.render()
    for _ in range(200):
        env.step(np.array([0.3, -0.3], dtype=np.float32))
    later = env.render()
    assert first.shape == later.shape == (240, 320, 3) and first.dtype == np.uint8
    # The robot turned on the spot and its trail grew: the frames differ, in a few places.
    changed = np.any(first != later, axis=-1).mean()
    assert 0.0005 < changed < 0.2, changed
    assert env.metadata["render_fps"] == 1000
    plain = gym.make("skidpad/Tracking-v0")
    plain.reset(seed=0)
    assert plain.render() is None
    # "human" opens skidpad's window (test_window.py); an unknown mode is refused, naming all.
    from skidpad.gym import TrackingEnv

    with pytest.raises(ValueError, match="'ansi' is not one of None, 'human', 'rgb_array'"):
        TrackingEnv(render_mode="ansi")


def test_record_video_writes_every_frame_of_an_episode(tmp_path):
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    sc = skidpad.Scenario("ellipse_ice_noisy", set={"duration": 0.1})
    env = RecordVideo(
        gym.make("skidpad/Tracking-v0", scenario=sc, render_mode="rgb_array", render_size=(320, 240)),
        str(tmp_path / "videos"),
        episode_trigger=lambda episode: True,
        fps=25,
        disable_logger=True,
    )
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
        steps += 1
        if terminated or truncated:
            break
    env.close()
    videos = sorted((tmp_path / "videos").glob("*.mp4"))
    assert len(videos) == 1, list((tmp_path / "videos").iterdir())
    from moviepy import VideoFileClip

    with VideoFileClip(str(videos[0])) as clip:
        frames = sum(1 for _ in clip.iter_frames())
        assert clip.size == [320, 240]
    # The reset's frame and one a step (101 rows from t = 0 to 0.1 s).
    assert frames == steps + 1 and steps == 101, (frames, steps)


def _reference_step(sim, a, tau_max, theta_weight=0.1, torque_cost=0.01, error_limit=2.0):
    """docs/model.md J.3 written out in NumPy, as the environments computed it before their rules
    moved to Rust: the observation, the reward and the flags of one step."""
    from skidpad.gym import observe

    a = np.clip(np.asarray(a, dtype=np.float64).reshape(2), -1.0, 1.0)
    try:
        m = sim.step((a[0] * tau_max, a[1] * tau_max))
        diverged = False
    except skidpad.Diverged:
        m, diverged = sim.measurement(), True
    row = sim.row()
    e_pos, e_theta = row["e_pos"], row["e_theta"]
    dt = sim.period
    reward = -(e_pos**2 + theta_weight * e_theta**2) * dt - torque_cost * float(a @ a) * dt
    terminated = diverged or not np.isfinite(e_pos) or e_pos > error_limit
    return observe(m.array(), sim.reference().array()), reward, terminated, sim.done and not terminated


@pytest.mark.parametrize("env_id", ["skidpad/Tracking-v0", "skidpad/SkidSteerTracking-v0"])
def test_the_rust_rules_give_the_episode_the_numpy_rules_give(env_id):
    env = gym.make(env_id, scenario=None) if env_id.endswith("SkidSteerTracking-v0") else gym.make(env_id)
    _, info = env.reset(seed=5)
    base = env.unwrapped._base.with_set({"sensors.seed": info["sensors_seed"]})
    sim = skidpad.Sim(base, controller="external", command="torque", record=False)
    sim.reset()
    rng = np.random.default_rng(0)
    for _ in range(600):
        a = rng.uniform(-1.2, 1.2, 2).astype(np.float32)
        obs, reward, terminated, truncated, _ = env.step(a)
        want = _reference_step(sim, a, env.unwrapped._tau_max)
        assert np.array_equal(obs, want[0]) and obs.dtype == np.float32
        assert reward == pytest.approx(want[1], rel=1e-15, abs=1e-300)
        assert (terminated, truncated) == want[2:]


def test_the_vector_env_gives_each_run_the_single_rules_and_autoresets_with_new_noise():
    sc = skidpad.Scenario("ellipse_ice_noisy", set={"duration": 0.05})
    venv = SkidpadVectorEnv(3, scenario=sc, threads=2)
    venv.reset(seed=11)
    # The sensor seeds the vector env draws, in its order: three at reset, then one per ended run.
    rng, _ = gym.utils.seeding.np_random(11)
    seeds = lambda k: [int(rng.integers(0, 2**31)) for _ in range(k)]  # noqa: E731
    sims = [skidpad.Sim(sc.with_set({"sensors.seed": s}), controller="external", command="torque", record=False) for s in seeds(3)]
    ended = np.zeros(3, dtype=bool)
    actions = np.random.default_rng(1).uniform(-1, 1, (130, 3, 2))
    resets = 0
    for a in actions:
        obs, reward, terminated, truncated, _ = venv.step(a)
        for i in range(3):
            if ended[i]:
                new = sc.with_set({"sensors.seed": seeds(1)[0]})
                sims[i] = skidpad.Sim(new, controller="external", command="torque", record=False)
                first = sims[i].reset()
                from skidpad.gym import observe

                assert np.array_equal(obs[i], observe(first.array(), sims[i].reference().array()))
                assert (reward[i], terminated[i], truncated[i]) == (0.0, False, False)
                resets += 1
                continue
            want = _reference_step(sims[i], a[i], venv._single._tau_max)
            assert np.array_equal(obs[i], want[0])
            assert reward[i] == pytest.approx(want[1], rel=1e-15)
            assert (terminated[i], truncated[i]) == want[2:]
        ended = terminated | truncated
    assert resets >= 3, "every run ended and came back at least once"


def test_render_mode_human_without_a_display_says_so():
    """Without X11 or Wayland, reset() of a "human" env raises RuntimeError that names the mode,
    the reason and the way out."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET")}
    code = (
        "import gymnasium as gym, skidpad\n"
        "env = gym.make('skidpad/Tracking-v0', render_mode='human')\n"
        "try:\n"
        "    env.reset(seed=0)\n"
        "except RuntimeError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120).stdout
    assert "render_mode='human'" in out and "DISPLAY" in out and "rgb_array" in out, out

