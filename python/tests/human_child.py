"""The child process of test_window.py's human-mode test: a Gymnasium episode watched in skidpad's
window (render_mode="human").

It steps 2 s of Tracking-v0 with zero torques, saves the frame that the offscreen renderer
draws of the same run (expected.npy) and a status file, waits for the flag file "close" (the
test closes the window meanwhile, as its user would), steps on, tries skidpad.open, and writes what happened."""

import json, os, pathlib, sys, time, warnings
import gymnasium as gym
import numpy as np
import skidpad

out = pathlib.Path(sys.argv[1])
size = (480, 360)
env = gym.make("skidpad/Tracking-v0", render_mode="human", render_size=size)
env.reset(seed=3)
action = np.zeros(2, dtype=np.float32)  # the robot rolls on from its initial speed, within the error limit
start = time.perf_counter()
for _ in range(2000):
    env.step(action)
wall = time.perf_counter() - start
env.render()  # the last step's frame, whatever the 60-a-second limit left out
time.sleep(1.0)
inner = env.unwrapped
np.save(out / "expected.npy", inner._frames.render(inner._sim, size[0], size[1], False))
(out / "status.json").write_text(json.dumps({"t": inner._sim.t, "wall": wall, "frames": inner._frames.window_frames()}))
while not (out / "close").exists():
    time.sleep(0.05)
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    for _ in range(200):
        env.step(action)
after = {"t": inner._sim.t, "warnings": [str(w.message) for w in caught]}
env.close()
try:  # winit allows one event loop per process, and the watch window has it
    skidpad.open("ellipse_ice")
except RuntimeError as e:
    after["open"] = str(e)
(out / "after.json").write_text(json.dumps(after))
