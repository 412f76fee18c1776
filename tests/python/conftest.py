"""Fixtures for the Python tests: a `safecell serve` on a free port.

The tests drive the server exactly as CoppeliaSim's users drive CoppeliaSim:
through the unchanged PyPI client (`coppeliasim-zmqremoteapi-client`). They
need the release binary (`cargo build --release`, or the one `cargo test
--release` builds); SAFECELL may name another.
"""

import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = pathlib.Path(os.environ.get("SAFECELL", ROOT / "target" / "release" / "safecell"))


def run_safecell(*args, **kwargs):
    """Run the binary to completion (from the repository root)."""
    return subprocess.run([str(BINARY), *args], cwd=ROOT, capture_output=True, text=True, **kwargs)


class Server:
    """A `safecell serve` child process; its port is read from its first line."""

    def __init__(self, scenario, out, *extra):
        if not BINARY.exists():
            pytest.fail(f"{BINARY} does not exist: build it with `cargo build --release`")
        self.out = pathlib.Path(out)
        self.process = subprocess.Popen(
            [str(BINARY), "serve", scenario, "--port", "0", "--out", str(out), "-q", *extra],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        line = self.process.stdout.readline()
        match = re.search(r"tcp://[^:]+:(\d+)", line)
        if not match:
            self.process.kill()
            pytest.fail(f"no endpoint from safecell serve: {line!r} {self.process.stderr.read()}")
        self.port = int(match.group(1))

    def client(self):
        from coppeliasim_zmqremoteapi_client import RemoteAPIClient

        return RemoteAPIClient(host="127.0.0.1", port=self.port)

    def stop(self):
        """End the server as a user does (Ctrl-C) and return its exit code."""
        if self.process.poll() is None:
            self.process.send_signal(2)
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
        return self.process.wait()


@pytest.fixture
def serve(tmp_path):
    servers = []

    def start(scenario="scenarios/test1.toml", *extra, out=None):
        s = Server(scenario, out or tmp_path / f"serve{len(servers)}", *extra)
        servers.append(s)
        return s

    yield start
    for s in servers:
        s.stop()


sys.path.insert(0, str(ROOT / "examples"))
