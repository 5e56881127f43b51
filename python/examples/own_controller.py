"""Your own controller on the ellipse across the ice, beside skidpad's GESO.

A PD law with feedforward: a Kanayama pose loop gives the body velocities to follow, a PD loop
on the velocity errors turns them into wheel torques through the robot's nominal mass and
inertia, and the reference's accelerations are fed forward. It sees only the Measurement (the
pose fix, the encoders, the gyro), as every skidpad controller does.

    python examples/own_controller.py [--out DIR]

writes DIR/own_controller.png: both position errors against time, and the two paths.
"""

from __future__ import annotations

import argparse
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import skidpad  # noqa: E402


class PDFeedforward:
    """τ = B⁻¹ · (nominal mass, inertia) · (feedforward + PD on the velocity errors)."""

    #: Sliders, should you open it in the window: skidpad.open(sc, controller=PDFeedforward(sc)).
    params = [("kp_v", 0.5, 50.0), ("kp_omega", 0.5, 50.0)]

    def __init__(self, sc: skidpad.Scenario) -> None:
        r, b, d = sc["robot.r"], sc["robot.b"], sc["robot.d"]
        mc, mw, ic, im = sc["robot.mc"], sc["robot.mw"], sc["robot.ic"], sc["robot.im"]
        self.r, self.b = r, b
        self.mass = mc + 2 * mw  # [kg]
        self.inertia = ic + mc * d**2 + 2 * mw * b**2 + 2 * im  # [kg m²] about the axle centre
        self.tau_max = sc["robot.tau_max"]
        self.k_x, self.k_y, self.k_theta = 3.0, 6.0, 4.0  # pose loop [1/s], [1/m²], [1/m]
        self.kp_v, self.kp_omega = 12.0, 12.0  # velocity loop [1/s]

    def control(self, m: skidpad.Measurement, r: skidpad.ReferenceSample, dt: float):
        x, y, theta = m.pose
        xr, yr, thr = r.pose
        c, s = math.cos(theta), math.sin(theta)
        e1 = c * (xr - x) + s * (yr - y)
        e2 = -s * (xr - x) + c * (yr - y)
        e3 = math.remainder(thr - theta, 2 * math.pi)
        v_d = r.v * math.cos(e3) + self.k_x * e1
        w_d = r.omega + r.v * (self.k_y * e2 + self.k_theta * math.sin(e3))
        force = self.mass * (r.v_dot + self.kp_v * (v_d - m.v))  # [N]
        moment = self.inertia * (r.omega_dot + self.kp_omega * (w_d - m.omega))  # [N m]
        tau_right = self.r / 2 * (force + moment / self.b)
        tau_left = self.r / 2 * (force - moment / self.b)
        clip = lambda t: max(-self.tau_max, min(self.tau_max, t))  # noqa: E731
        return clip(tau_right), clip(tau_left)


def run_own(sc: skidpad.Scenario) -> dict:
    """Runs the scenario with the PD law in place of its own; the telemetry as arrays."""
    law = PDFeedforward(sc)
    sim = skidpad.Sim(sc, controller="external")
    m = sim.reset()
    while not sim.done:
        m = sim.step(law.control(m, sim.reference(), sim.period))
    return sim.log(["t", "x", "y", "x_ref", "y_ref", "e_pos"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("."), help="folder for the PNG")
    args = parser.parse_args()
    sc = skidpad.Scenario("ellipse_ice")
    own = run_own(sc)
    geso = skidpad.run(sc, columns=["t", "x", "y", "e_pos"]).columns
    window = own["t"] >= sc["metric_from"]
    rms = lambda e: float(np.sqrt(np.mean(e[window] ** 2)))  # noqa: E731
    print(f"RMS position error over t >= {sc['metric_from']} s: PD + feedforward {rms(own['e_pos']) * 1000:.2f} mm, GESO {rms(geso['e_pos']) * 1000:.2f} mm")

    fig, (ax_e, ax_xy) = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1.6, 1]})
    ax_e.semilogy(own["t"], np.maximum(own["e_pos"], 1e-6), label="your PD + feedforward", color="#0072B2")
    ax_e.semilogy(geso["t"], np.maximum(geso["e_pos"], 1e-6), label="skidpad's GESO", color="#D55E00")
    ax_e.set_xlabel("t [s]")
    ax_e.set_ylabel("position error e_pos [m]")
    ax_e.set_title("ellipse_ice: tracking error (the ice patch in the top arc)")
    ax_e.grid(True, which="both", alpha=0.3)
    ax_e.legend()
    ax_xy.plot(own["x_ref"], own["y_ref"], color="0.6", lw=3, label="reference")
    ax_xy.plot(own["x"], own["y"], color="#0072B2", lw=1, label="PD + feedforward")
    ax_xy.plot(geso["x"], geso["y"], color="#D55E00", lw=1, ls="--", label="GESO")
    ax_xy.add_patch(plt.Rectangle((-3.0, 4.5), 6.0, 3.0, color="#56B4E9", alpha=0.3, label="ice, μ = 0.15"))
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.legend(loc="center", fontsize=8)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "own_controller.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
