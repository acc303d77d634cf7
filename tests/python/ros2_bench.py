"""Where the ROS 2 tests run their nodes: a network namespace of their own with only a loopback
interface (``ip netns``; the tests run as root in CI), a ROS domain per test worker, the
discovery range LOCALHOST and kinstack's loopback Fast DDS profile. So no ROS 2 traffic of a
test can leave this machine, nor meet another test's."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import uuid
from pathlib import Path

HERE = Path(__file__).parent
PROBE = HERE / "ros2_probe.py"


def domain_id() -> int:
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    return 60 + int(worker.removeprefix("gw") or 0) % 40


class RosBench:
    def __init__(self):
        from kinstack import ros2

        self.env = dict(os.environ) | ros2.loopback_environment(domain_id())
        self.env.pop("PYTHONPATH", None)
        self.ns = f"ks-ros-{uuid.uuid4().hex[:8]}"
        add = subprocess.run(["ip", "netns", "add", self.ns], capture_output=True, text=True)
        if add.returncode != 0:
            raise RuntimeError(f"the ROS 2 tests need a network namespace (ip netns add, as root): {add.stderr.strip()}")
        subprocess.run(["ip", "netns", "exec", self.ns, "ip", "link", "set", "lo", "up"], check=True)
        self.procs: list[subprocess.Popen] = []

    def interfaces(self) -> list[str]:
        out = subprocess.run(["ip", "netns", "exec", self.ns, "ip", "-o", "link"], capture_output=True, text=True).stdout
        return [line.split(":")[1].strip() for line in out.splitlines()]

    def spawn(self, *args) -> subprocess.Popen:
        p = subprocess.Popen(["ip", "netns", "exec", self.ns, *map(str, args)], env=self.env, stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        self.procs.append(p)
        return p

    def kinstack(self, *args) -> subprocess.Popen:
        return self.spawn(sys.executable, "-m", "kinstack.cli", *args)

    def probe(self, *args) -> subprocess.Popen:
        return self.spawn(sys.executable, PROBE, *args)

    @staticmethod
    def finish(p: subprocess.Popen, timeout: float = 60.0) -> str:
        try:
            out, _ = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            out, _ = p.communicate()
            raise AssertionError(f"{p.args} did not end within {timeout} s:\n{out}") from None
        return out

    @staticmethod
    def interrupt(p: subprocess.Popen) -> None:
        p.send_signal(signal.SIGINT)

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
            p.communicate()  # (and closes its pipe)
        subprocess.run(["ip", "netns", "delete", self.ns], capture_output=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def wait_for_line(p: subprocess.Popen, start: str, timeout: float, anywhere: bool = False) -> str:
    """Reads ``p``'s output until a line that starts with ``start`` (or, ``anywhere``, holds it)
    (AssertionError after ``timeout`` [s] or when the process ends first). The lines read are
    consumed: a later ``finish`` returns what follows; the lines read, up to that one, are
    returned."""
    import select

    end = time.monotonic() + timeout
    read = ""
    while time.monotonic() < end:
        ready, _, _ = select.select([p.stdout], [], [], max(0.0, end - time.monotonic()))
        if not ready:
            break
        line = p.stdout.readline()
        if not line:
            raise AssertionError(f"{p.args} ended before printing {start!r}")
        read += line
        if line.startswith(start) or (anywhere and start in line):
            return read
    raise AssertionError(f"{p.args} printed no {start!r} within {timeout} s")


def read_json(path: Path, timeout: float = 5.0) -> dict:
    end = time.monotonic() + timeout
    while not path.exists() and time.monotonic() < end:
        time.sleep(0.1)
    return json.loads(path.read_text())
