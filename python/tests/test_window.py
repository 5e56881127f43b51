"""The user's controller in the real window under Xvfb (docs/model.md J.4): it drives the robot,
a slider edit changes its gain, and an exception stops the run with its text in the status line
while the window stays open. Needs Xvfb and a Vulkan or GL adapter (.ci/run installs both)."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

Xlib = pytest.importorskip("Xlib", reason="python-xlib drives the window (pip install python-xlib)")
import Xlib.protocol.event  # noqa: E402
from Xlib import X, display  # noqa: E402
from Xlib.ext import xtest  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
BACKGROUND = (248, 248, 248)  # egui's light panel
RAIL = (230, 230, 230)  # a slider's rail
VERMILLION = (213, 94, 0)  # the status line's colour for a stop (render::palette)


@pytest.fixture
def xvfb():
    if shutil.which("Xvfb") is None:
        pytest.fail("Xvfb is missing: apt-get install xvfb (.ci/run installs it)")
    for number in range(80, 120):
        if not pathlib.Path(f"/tmp/.X{number}-lock").exists():
            break
    # -noreset: otherwise the server resets each time its last client leaves, and drops a
    # connection made during the reset.
    server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1600x900x24", "-nolisten", "tcp", "-noreset"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 10
    while not pathlib.Path(f"/tmp/.X11-unix/X{number}").exists():
        assert time.time() < deadline, "Xvfb did not start"
        time.sleep(0.05)
    yield f":{number}"
    server.terminate()
    server.wait(timeout=5)


def wait_for(what, check, timeout=60.0):
    deadline = time.time() + timeout
    while time.time() < deadline:
        value = check()
        if value:
            return value
        time.sleep(0.1)
    pytest.fail(f"timed out waiting for {what}")


def status(path: pathlib.Path):
    try:
        return json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None


def screenshot(d) -> np.ndarray:
    root = d.screen().root
    geometry = root.get_geometry()
    raw = root.get_image(0, 0, geometry.width, geometry.height, X.ZPixmap, 0xFFFFFFFF).data
    bgrx = np.frombuffer(raw, dtype=np.uint8).reshape(geometry.height, geometry.width, 4)
    return bgrx[:, :, [2, 1, 0]].astype(int)


def first_slider_rail(pixels: np.ndarray):
    """(x_start, x_end, y) of the first slider rail in the left panel: a band mostly of the rail
    colour, 85 to 130 px long from the panel's edge, and at most 9 px high (a button is taller)."""
    for y in range(60, 500):
        drawn = np.any(pixels[y, :300] != BACKGROUND, axis=1)
        runs = np.flatnonzero(np.diff(np.concatenate([[0], drawn.astype(int), [0]])))
        for start, end in zip(runs[::2], runs[1::2]):
            if not (start < 20 and 85 <= end - start <= 130):
                continue
            span = slice(start, end)
            rail = np.mean(np.all(pixels[y, span] == RAIL, axis=1))
            # Background above and below, but where the handle overhangs the rail.
            above = np.mean(np.all(pixels[y - 2, span] == BACKGROUND, axis=1))
            below = np.mean(np.all(pixels[y + 9, span] == BACKGROUND, axis=1))
            if rail > 0.7 and above > 0.7 and below > 0.7:
                return start, end, y + 3
    pytest.fail("no slider rail in the left panel")


def drag(d, x: int, y: int) -> None:
    """Presses at (x − 30, y), drags to (x, y) and lets go, slowly enough for a software-rendered
    frame to see each part."""
    xtest.fake_input(d, X.MotionNotify, x=x - 30, y=y)
    d.sync()
    time.sleep(0.4)
    xtest.fake_input(d, X.ButtonPress, 1)
    d.sync()
    for step in range(1, 7):
        time.sleep(0.15)
        xtest.fake_input(d, X.MotionNotify, x=x - 30 + 5 * step, y=y)
        d.sync()
    time.sleep(0.4)
    xtest.fake_input(d, X.ButtonRelease, 1)
    d.sync()


def close_window(d) -> None:
    """Asks skidpad's window to close, as a window manager's close button does."""
    root = d.screen().root
    wm_protocols = d.intern_atom("WM_PROTOCOLS")
    wm_delete = d.intern_atom("WM_DELETE_WINDOW")
    for window in root.query_tree().children:
        name = window.get_wm_name() or ""
        if name.startswith("skidpad"):
            event = Xlib.protocol.event.ClientMessage(window=window, client_type=wm_protocols, data=(32, [wm_delete, X.CurrentTime, 0, 0, 0]))
            window.send_event(event)
            d.flush()
            return
    pytest.fail("no skidpad window to close")


def vermillion_in_top_bar(pixels: np.ndarray) -> int:
    top = pixels[:26]
    return int(np.sum(np.all(np.abs(top - VERMILLION) <= 40, axis=2)))


def test_a_python_controller_drives_the_window_takes_a_slider_and_shows_its_exception(xvfb, tmp_path):
    state, flag = tmp_path / "status.json", tmp_path / "raise"
    env = dict(os.environ, DISPLAY=xvfb)
    env.setdefault("XDG_RUNTIME_DIR", str(tmp_path))
    child = subprocess.Popen([sys.executable, str(HERE / "window_child.py"), str(state), str(flag)], env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = wait_for("the controller's first calls", lambda: status(state))
        assert first["gain"] == 2.0
        moving = wait_for("the robot to move", lambda: (s := status(state)) and s["t"] > first["t"] + 0.5 and s)
        assert moving["x"] != first["x"], "the torques moved the robot"
        d = display.Display(xvfb)
        time.sleep(1.0)  # a frame or two with the panel drawn
        pixels = screenshot(d)
        assert vermillion_in_top_bar(pixels) < 20, "no stop shown while it runs"
        x0, x1, y = first_slider_rail(pixels)
        # Without a window manager the first drag may only give the window the pointer's focus.
        for _ in range(3):
            drag(d, x1 - 2, y)
            try:
                edited = wait_for("the slider's gain to reach the controller", lambda: (s := status(state)) and s["gain"] > 9.0 and s, timeout=5)
                break
            except pytest.fail.Exception:
                continue
        else:
            pytest.fail("three drags of the gain slider did not reach the controller")
        assert edited["gain"] <= 10.0
        flag.touch()
        time.sleep(1.5)
        stopped = status(state)["calls"]
        time.sleep(1.0)
        assert status(state)["calls"] == stopped, "the run stopped at the exception"
        assert child.poll() is None, "the window stays open"
        assert vermillion_in_top_bar(screenshot(d)) > 100, "the status line shows the stop"
        close_window(d)
        out, err = child.communicate(timeout=20)
        assert child.returncode == 0, err
        assert "ValueError: boom from the test" in err, "the traceback went to stderr"
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()


def test_ctrl_c_closes_the_window_and_saves_its_session(xvfb, tmp_path):
    """SIGINT while a Python controller drives the window closes it, saves the session in a new
    file in the working directory, and raises KeyboardInterrupt naming that file."""
    import signal

    child_code = (
        # A background job inherits SIGINT ignored: put Python's handler back.
        "import signal, skidpad, pathlib\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "class Law:\n"
        "    def control(self, m, r, dt):\n"
        "        pathlib.Path('running').touch()\n"
        "        return (2.0, 2.0)\n"
        "try:\n"
        "    skidpad.open(skidpad.Scenario('seed000_s0', set={'duration': 60.0}), controller=Law())\n"
        "except KeyboardInterrupt as e:\n"
        "    print('interrupted:', e.rescued, flush=True)\n"
    )
    env = dict(os.environ, DISPLAY=xvfb)
    env.setdefault("XDG_RUNTIME_DIR", str(tmp_path))
    child = subprocess.Popen([sys.executable, "-c", child_code], env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        wait_for("the controller's first call", lambda: (tmp_path / "running").exists())
        time.sleep(1.0)
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=20)
        saved = tmp_path / "seed000_s0.rescued.session.toml"
        assert child.returncode == 0, err
        assert "interrupted: the session" in out and str(saved) in out, out
        assert "without your controller" in out, "it says the record cannot hold the user's law"
        record = saved.read_text()
        assert "until = " in record and "[scenario]" in record
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()


def skidpad_windows(d) -> list:
    return [w for w in d.screen().root.query_tree().children if (w.get_wm_name() or "").startswith("skidpad")]


def test_render_mode_human_shows_the_episode_in_real_time_in_skidpads_window(xvfb, tmp_path):
    """gym.make(..., render_mode="human"): skidpad's window opens on the episode and shows the
    frame the offscreen renderer draws of the same run, as fast as the wall clock; closing the
    window leaves the episode running (with a warning)."""
    env = dict(os.environ, DISPLAY=xvfb)
    env.setdefault("XDG_RUNTIME_DIR", str(tmp_path))
    child = subprocess.Popen([sys.executable, str(HERE / "human_child.py"), str(tmp_path)], env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        shown = wait_for("the episode's 2 s", lambda: status(tmp_path / "status.json"), timeout=90)
        # Real time: 2 s of the episode take 2 s of wall time, not the 0.1 s they take unwatched.
        assert shown["t"] == pytest.approx(2.0)
        assert 1.95 <= shown["wall"] <= 3.0, shown
        # At most 60 frames a second reach the window (the last one forced), and most do.
        assert 60 <= shown["frames"] <= 2 * 61 + 2, shown
        d = display.Display(xvfb)
        (window,) = skidpad_windows(d)
        geometry = window.get_geometry()
        assert (geometry.width, geometry.height) == (480, 360)
        assert "ellipse_ice_noisy" in window.get_wm_name()
        shot = screenshot(d)[geometry.y : geometry.y + 360, geometry.x : geometry.x + 480]
        expected = np.load(tmp_path / "expected.npy").astype(int)
        differ = np.mean(np.any(np.abs(shot - expected) > 8, axis=2))
        # Measured on lavapipe: the same pixels.
        assert differ < 0.002, f"{differ:.2%} of the window's pixels differ from the offscreen frame"
        close_window(d)
        wait_for("the window to close", lambda: not skidpad_windows(d), timeout=20)
        (tmp_path / "close").touch()
        after = wait_for("the episode after the window closed", lambda: status(tmp_path / "after.json"), timeout=30)
        assert after["t"] == pytest.approx(2.2), "the episode went on"
        assert any("window was closed" in w for w in after["warnings"]), after
        assert "one event loop per process" in after.get("open", ""), after
        out, err = child.communicate(timeout=20)
        assert child.returncode == 0, err
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()
