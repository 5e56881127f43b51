"""Gymnasium environments on skidpad's plant: ``skidpad/Tracking-v0``,
``skidpad/Regulation-v0`` and ``skidpad/SkidSteerTracking-v0``, registered when ``skidpad`` is imported (where gymnasium is
installed), and a vector environment over :class:`skidpad.Batch`.

Both are pure Python on top of :class:`skidpad.Sim`: the physics, the sensors and their noise
run in Rust, exactly as ``skidpad run`` runs them.
"""

from __future__ import annotations

import time
import warnings
from typing import Any, Optional, Union

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv

from . import _skidpad
from ._batch import Batch
from ._result import _scenario
from ._skidpad import Scenario, Sim

#: The observation's entries, in order.
OBSERVATION_FIELDS = (
    "e_1",  # along-track error in the robot frame [m]: cos θ (x_r − x) + sin θ (y_r − y)
    "e_2",  # cross-track error in the robot frame [m]: −sin θ (x_r − x) + cos θ (y_r − y)
    "e_3",  # heading error θ_r − θ, wrapped to (−π, π] [rad]
    "v",  # measured forward velocity [m/s]
    "omega",  # measured yaw rate [rad/s]
    "v_r",  # reference speed [m/s] (0 for regulation)
    "omega_r",  # reference yaw rate [rad/s]
    "wheel_rate_a",  # encoder rates [rad/s] (diff drive: right, left; skid steer: left, right)
    "wheel_rate_b",
)


def observe(m: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The observation from measurements ``m`` (..., 10) and references ``r`` (..., 8): the
    tracking errors of the *measured* pose, and what the robot measures (float32, within
    ``OBSERVATION_HIGH``; NaN, after a divergence, reads 0)."""
    x, y, theta = m[..., 1], m[..., 2], m[..., 3]
    dx, dy = r[..., 1] - x, r[..., 2] - y
    c, s = np.cos(theta), np.sin(theta)
    e3 = np.remainder(r[..., 3] - theta + np.pi, 2 * np.pi) - np.pi
    obs = np.stack(
        [c * dx + s * dy, -s * dx + c * dy, e3, m[..., 4], m[..., 5], r[..., 4], r[..., 5], m[..., 6], m[..., 7]],
        axis=-1,
    )
    return np.clip(np.nan_to_num(obs), -OBSERVATION_HIGH, OBSERVATION_HIGH).astype(np.float32)


#: Bounds of the observation's entries: past ±1000 m, m/s or rad/s (±10⁴ rad/s for the wheels)
#: the run has diverged (its bounds are those), and e_3 is wrapped.
OBSERVATION_HIGH = np.array([1e3, 1e3, np.pi, 1e3, 1e3, 1e3, 1e3, 1e4, 1e4], dtype=np.float32)


def _spaces() -> tuple:
    observation = spaces.Box(-OBSERVATION_HIGH, OBSERVATION_HIGH, dtype=np.float32)
    action = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
    return observation, action


class SkidpadEnv(gym.Env):
    """A robot of skidpad's driven by normalised wheel (or side) torques.

    - **Action**: ``a`` in [−1, 1]², the torques ``a · robot.tau_max`` [N m], right then left.
    - **Observation**: float32, the entries of ``skidpad.gym.OBSERVATION_FIELDS``: the tracking
      errors of the measured pose in the robot's frame, and what the sensors give. Nothing of the
      true state.
    - **Reward** per control period ``dt``: ``−(e_pos² + theta_weight · e_θ²) · dt −
      torque_cost · |a|² · dt``, from the true errors of the telemetry row (e_pos [m], e_θ
      [rad]).
    - **terminated** when the run diverges or e_pos passes ``error_limit`` [m]; **truncated**
      at the scenario's duration.
    - ``reset(seed=...)`` seeds ``sensors.seed``: the same seed gives the same episode, another
      seed another noise (on scenarios whose sensors are noisy).
    - ``render_mode="rgb_array"``: ``render()`` returns the frame ``skidpad shot`` draws, an
      (H, W, 3) uint8 array of ``render_size`` = (W, H) pixels [px], the scene with its trail,
      and the overlay with its plots where ``render_plots``. ``metadata["render_fps"]`` is the
      control rate, real time; pass ``fps=`` to ``RecordVideo`` for a slower film.
    - ``render_mode="human"``: skidpad's window shows the episode as it is stepped, in real
      time (``step`` waits for the wall clock; frames at most 60 a second): the scene of
      ``render_size``, with the plots beside it where ``render_plots``. The window only shows
      (it has no controls; the scene pans and zooms, and fits again when the robot leaves
      it); closing it leaves the episode running unseen, and ``close()`` closes it. It needs X11 or Wayland (Linux) and a display.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 1000}

    def __init__(
        self,
        scenario: Union[Scenario, str],
        error_limit: float = 2.0,
        theta_weight: float = 0.1,
        torque_cost: float = 0.01,
        render_mode: Optional[str] = None,
        render_size: tuple = (640, 480),
        render_plots: bool = False,
    ) -> None:
        if render_mode not in (None, "human", "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} is not one of None, 'human', 'rgb_array'")
        self.render_mode = render_mode
        self._render_size = (int(render_size[0]), int(render_size[1]))
        self._render_plots = bool(render_plots)
        self._frames = _skidpad._Frames() if render_mode is not None else None
        # Human mode: (wall clock, simulated time) at the episode's first frame, for real time.
        self._clock: Optional[tuple] = None
        self._ended = False
        self._window_closed = False
        self._base = _scenario(scenario)
        # Checks that the plant takes torques, and fails here rather than in reset.
        Sim(self._base, controller="external", command="torque", record=False)
        self._tau_max = float(self._base["robot.tau_max"])
        self._error_limit = float(error_limit)
        self._theta_weight = float(theta_weight)
        self._torque_cost = float(torque_cost)
        self._dt = self._base.control_period
        self._rules = _skidpad._EnvRules(self._tau_max, self._error_limit, self._theta_weight, self._torque_cost, self._dt)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self._dt)}
        self.observation_space, self.action_space = _spaces()
        self._sim: Optional[Sim] = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        sensor_seed = int(self.np_random.integers(0, 2**31))
        scenario = self._base.with_set({"sensors.seed": sensor_seed})
        self._sim = Sim(scenario, controller="external", command="torque", record=False)
        m = self._sim.reset()
        if self._frames is not None:
            self._frames.clear()
        self._clock = None
        self._ended = False
        if self.render_mode == "human":
            self._show(now=True)
        return observe(m.array(), self._sim.reference().array()), {"sensors_seed": sensor_seed}

    def step(self, action: Any):
        if self._sim is None:
            raise RuntimeError("step() before reset()")
        # The rules of docs/model.md J.3 in one Rust call: the observation, the reward, termination.
        obs, reward, terminated, truncated, diverged = self._sim._env_step(action, self._rules)
        if self._frames is not None:
            self._frames.keep(self._sim)
        if self.render_mode == "human":
            # The episode's last frame goes at once (once: steps past the end are the caller's).
            ended = bool(terminated or truncated)
            self._show(now=ended and not self._ended)
            self._ended = ended
        return obs, reward, terminated, truncated, {} if diverged is None else {"diverged": diverged}

    def render(self) -> Optional[np.ndarray]:
        """The frame now under ``render_mode="rgb_array"``; under ``"human"`` the window shows it
        (``step`` does this itself) and this returns None, as it does without a render mode."""
        if self._frames is None:
            return None
        if self._sim is None:
            raise RuntimeError("render() before reset()")
        if self.render_mode == "human":
            self._show(now=True)
            return None
        width, height = self._render_size
        return self._frames.render(self._sim, width, height, self._render_plots)

    def _show(self, now: bool) -> None:
        """Sends the window the run now, once the wall clock has caught up with it."""
        if self._window_closed:
            return
        if self._clock is not None:
            wall_start, sim_start = self._clock
            ahead = (self._sim.t - sim_start) - (time.perf_counter() - wall_start)
            if ahead > 0:
                time.sleep(ahead)
        width, height = self._render_size
        if not self._frames.show(self._sim, width, height, self._render_plots, now):
            self._window_closed = True
            warnings.warn("the render window was closed: the episode goes on unseen", stacklevel=3)
        if self._clock is None:
            # The episode's clock starts once its first frame is up (the window opens slowly).
            self._clock = (time.perf_counter(), self._sim.t)

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close_window()
        super().close()


class TrackingEnv(SkidpadEnv):
    """``skidpad/Tracking-v0``: the diff-drive robot on the ellipse across the ice patch, with
    onboard sensor noise (the built-in ``ellipse_ice_noisy``); any tracking scenario whose plant
    takes torques through ``scenario=``."""

    def __init__(self, scenario: Union[Scenario, str] = "ellipse_ice_noisy", **kwargs: Any) -> None:
        super().__init__(scenario, **kwargs)


#: The onboard sensors of ``Regulation-v0`` and ``SkidSteerTracking-v0``: those of
#: ``ellipse_ice_noisy`` (docs/model.md H).
REGULATION_SENSORS = {
    "sensors.kind": "onboard",
    "sensors.encoder_cpr": 4096,
    "sensors.gyro_noise": 0.005,
    "sensors.pose_noise_xy": 0.005,
    "sensors.pose_noise_theta": 0.005,
}


class RegulationEnv(SkidpadEnv):
    """``skidpad/Regulation-v0``: the four-wheel skid steer on the rapier plant, driven to its
    target pose by side torques (the built-in ``ssmr_rapier_gamma8``, with the noisy onboard
    sensors of ``REGULATION_SENSORS``)."""

    def __init__(self, scenario: Union[Scenario, str, None] = None, **kwargs: Any) -> None:
        if scenario is None:
            scenario = Scenario("ssmr_rapier_gamma8", set=REGULATION_SENSORS)
        super().__init__(scenario, **kwargs)


class SkidSteerTrackingEnv(SkidpadEnv):
    """``skidpad/SkidSteerTracking-v0``: the four-wheel skid steer on the rapier plant tracking an
    ellipse of its own size across an ice patch (the built-in ``ssmr_track_ice``) by side
    torques, with the noisy onboard sensors of ``REGULATION_SENSORS``."""

    def __init__(self, scenario: Union[Scenario, str, None] = None, **kwargs: Any) -> None:
        if scenario is None:
            scenario = Scenario("ssmr_track_ice", set=REGULATION_SENSORS)
        super().__init__(scenario, **kwargs)


class SkidpadVectorEnv(VectorEnv):
    """``num_envs`` copies of an environment stepped together on Rust threads by
    :class:`skidpad.Batch`; the same observation, action and reward as :class:`SkidpadEnv`.
    Sub-environments that end are reset on the next step (autoreset ``NEXT_STEP``)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        scenario: Union[Scenario, str] = "ellipse_ice_noisy",
        threads: Optional[int] = None,
        error_limit: float = 2.0,
        theta_weight: float = 0.1,
        torque_cost: float = 0.01,
    ) -> None:
        self._single = SkidpadEnv(scenario, error_limit, theta_weight, torque_cost)
        self.num_envs = int(num_envs)
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = gym.vector.utils.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, self.num_envs)
        self._threads = threads
        self._batch: Optional[Batch] = None
        self._ended = np.zeros(self.num_envs, dtype=bool)

    def _scenario_for(self) -> Scenario:
        seed = int(self.np_random.integers(0, 2**31))
        return self._single._base.with_set({"sensors.seed": seed})

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        if seed is not None:
            self._np_random, self._np_random_seed = gym.utils.seeding.np_random(seed)
        scenarios = [self._scenario_for() for _ in range(self.num_envs)]
        self._batch = Batch(scenarios, controller="external", command="torque", threads=self._threads)
        m = self._batch.reset()
        self._ended[:] = False
        return observe(m, self._batch.reference()), {}

    def step(self, actions: Any):
        if self._batch is None:
            raise RuntimeError("step() before reset()")
        a = np.ascontiguousarray(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2))
        # The autoreset (NEXT_STEP): the runs that ended start again, with new noise.
        resets = [(int(i), self._scenario_for()) for i in np.flatnonzero(self._ended)]
        obs, reward, terminated, truncated = self._batch._inner.env_step(a, self._single._rules, resets)
        for i, scenario in resets:
            self._batch.scenarios[i] = scenario
        self._ended = terminated | truncated
        return obs, reward, terminated, truncated, {}


def register_envs() -> None:
    """Registers ``skidpad/Tracking-v0``, ``skidpad/Regulation-v0`` and
    ``skidpad/SkidSteerTracking-v0`` (once)."""
    for env_id, entry in (
        ("skidpad/Tracking-v0", "skidpad.gym:TrackingEnv"),
        ("skidpad/Regulation-v0", "skidpad.gym:RegulationEnv"),
        ("skidpad/SkidSteerTracking-v0", "skidpad.gym:SkidSteerTrackingEnv"),
    ):
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry)
