"""The child process of test_window.py: a Python controller in the skidpad window.

It drives the robot with constant torques (gain, gain) [N m], writes what it sees to a status
file every 20 calls, and raises once the flag file exists."""

import json, os, sys
import skidpad
status, flag = sys.argv[1], sys.argv[2]
class Law:
    params = [("gain", 0.0, 10.0)]
    def __init__(self):
        self.gain = 2.0
        self.calls = 0
    def control(self, m, r, dt):
        self.calls += 1
        if self.calls % 20 == 0:
            with open(status + ".tmp", "w") as f:
                json.dump({"calls": self.calls, "gain": self.gain, "t": m.t, "x": m.pose[0], "y": m.pose[1]}, f)
            os.replace(status + ".tmp", status)
        if os.path.exists(flag):
            raise ValueError("boom from the test")
        return (self.gain, self.gain)
skidpad.open(skidpad.Scenario("seed000_s0", set={"duration": 60.0}), controller=Law())
