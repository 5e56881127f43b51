"""Shared helpers: the `skidpad` CLI that the Python front must agree with, CSV reading, and a
child process to send a Ctrl-C to."""

from __future__ import annotations

import csv
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def cli() -> str:
    """The CLI binary: $SKIDPAD_BIN, else the release build of this checkout, else PATH."""
    for candidate in (os.environ.get("SKIDPAD_BIN"), ROOT / "target" / "release" / "skidpad"):
        if candidate and pathlib.Path(candidate).is_file():
            return str(candidate)
    found = shutil.which("skidpad")
    if found is None:
        pytest.fail("no skidpad binary: build it with `cargo build --release` (or set SKIDPAD_BIN)")
    return found


def cli_csv(tmp_path: pathlib.Path, scenario: str, *args: str) -> dict:
    """Runs `skidpad run SCENARIO --csv` and reads the table back: column -> float64 array, NaN
    for empty cells. Python's float() reads the CSV's shortest round-trip text exactly."""
    out = tmp_path / f"{scenario}.csv"
    subprocess.run([cli(), "run", scenario, "--csv", str(out), *args], check=True, capture_output=True)
    with out.open(newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(cell) if cell else np.nan for cell in row] for row in reader]
    table = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    return {name: table[:, i] for i, name in enumerate(header)}


def assert_bit_identical(a: np.ndarray, b: np.ndarray, what: str) -> None:
    """Equal bit for bit: the same float64 bit patterns, NaN where both are empty. The CSV writes
    −0 as `0`, so a zero matches a zero of either sign (and nothing else does)."""
    assert a.shape == b.shape, f"{what}: {a.shape} rows against {b.shape}"
    same = (a.view(np.uint64) == b.view(np.uint64)) | (np.isnan(a) & np.isnan(b)) | ((a == 0) & (b == 0))
    if not same.all():
        first = int(np.flatnonzero(~same)[0])
        pytest.fail(f"{what}: row {first} differs: {a[first]!r} against {b[first]!r} ({(~same).sum()} rows)")


def interrupt_child(code: str, delay: float, timeout: float = 60.0) -> tuple:
    """Runs the Python source ``code`` in a child, sends it SIGINT ``delay`` s after it prints
    ``ready``, and returns the lines it printed before ``ready``, those after, and the seconds it
    took to end after the signal."""
    # A shell's background job inherits SIGINT ignored, and Python then installs no
    # KeyboardInterrupt handler: put it back, as an interactive Python has it.
    prelude = "import signal\nsignal.signal(signal.SIGINT, signal.default_int_handler)\n"
    child = subprocess.Popen([sys.executable, "-c", prelude + code], stdout=subprocess.PIPE, text=True)
    before = []
    for line in child.stdout:
        if line.strip() == "ready":
            break
        before.append(line.strip())
    else:
        child.wait(timeout=timeout)
        pytest.fail(f"the child ended without 'ready': {before}")
    time.sleep(delay)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=timeout)
    return before, out.splitlines(), time.monotonic() - sent
