"""The window, with your controller in it (``skidpad.open``)."""

from __future__ import annotations

import threading
from typing import Any, Optional, Union

from . import _skidpad
from ._result import _scenario
from ._skidpad import Scenario

_opened = False


def open(scenario: Union[Scenario, str] = "ellipse_ice", controller: Optional[Any] = None) -> None:
    """Opens the skidpad window on ``scenario`` on this (the main) thread, until it is closed.

    With ``controller=obj``, ``obj.control(m, r, dt)`` drives the robot in place of the
    scenario's law: it gets the Measurement, the ReferenceSample and the control period ``dt``
    [s], and returns a command as ``Sim.step`` takes it (``obj.command = "torque"`` or
    ``"velocity"`` picks its kind where the plant takes either). ``obj.reset()``, where it
    exists, is called at each reset and seek. The numbers that ``obj.params`` names as
    ``(name, low, high)`` become sliders under "Your controller": moving one sets
    ``obj.<name>``, live. An exception in ``control`` stops the run with its text in the status
    line (and its traceback on stderr); the window stays open, and R starts the run again.
    Moving a slider is an edit of the session: a seek back replays it at its step.

    Ctrl-C closes the window with its session (the scenario and its edits, not your
    controller) saved in a new ``NAME.rescued.session.toml`` in the working directory, and
    raises ``KeyboardInterrupt``, whose ``.rescued`` says where.

    winit allows one window per process: a second ``open`` raises RuntimeError."""
    global _opened
    if threading.current_thread() is not threading.main_thread():
        raise RuntimeError("skidpad.open runs the window on the main thread: call it from there")
    if _opened:
        raise RuntimeError("skidpad.open: one window per process (a winit limit); start a new process")
    sc = _scenario(scenario)
    _opened = True
    _skidpad.open(sc, controller)
