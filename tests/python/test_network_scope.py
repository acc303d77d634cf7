"""What kinstack starts on the network: a Ray cluster it starts for a sweep listens on loopback
only (Ray has no authentication: a cluster open on every interface runs anyone's code), and the
viewer's websocket, which carries the whole scene, answers pages of its own origin only."""

from __future__ import annotations

import ipaddress
from pathlib import Path

import pytest

from conftest import require
from kinstack import sweep as W
from kinstack.runner import run as run_scenario


def listening_sockets() -> set[tuple[str, int]]:
    """(address, port) of every listening TCP socket of this machine, from /proc/net/tcp{,6}."""
    found = set()
    for name, width in (("tcp", 8), ("tcp6", 32)):
        path = Path("/proc/net") / name
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A":  # TCP_LISTEN
                continue
            hex_addr, hex_port = fields[1].split(":")
            raw = bytes.fromhex(hex_addr)
            # The kernel writes each 32-bit word in host (little-endian) order.
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            found.add((str(ipaddress.ip_address(raw)), int(hex_port, 16)))
    return found


def is_loopback(address: str) -> bool:
    ip = ipaddress.ip_address(address)
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback


def test_the_listing_sees_a_socket_on_every_interface():
    # The check below is only as good as the listing: a socket bound to 0.0.0.0 must show as such.
    import socket

    s = socket.socket()
    s.bind(("0.0.0.0", 0))
    s.listen()
    try:
        assert ("0.0.0.0", s.getsockname()[1]) in listening_sockets() and not is_loopback("0.0.0.0")
    finally:
        s.close()


@pytest.mark.ray
def test_a_ray_cluster_started_by_a_sweep_listens_on_loopback_only(tmp_path):
    ray = require("ray", "the Ray engine")
    if ray.is_initialized():
        ray.shutdown()
    before = listening_sockets()
    started = W._ray_init(ray, 1, None)
    try:
        assert started
        spec = W.from_dict({"scenario": "obstacle", "runs": 2, "seed": 1, "duration": 1.0,
                            "vary": [{"key": "tasks[1].activation", "choice": [0.04, 0.05]}]})
        assert W.run(spec, tmp_path, engine="ray", workers=1)["runs"] == 2  # workers started and ran
        new = listening_sockets() - before
        # Not vacuous: the GCS, the raylet, the workers and the agents listen somewhere.
        assert len(new) >= 3, new
        assert all(is_loopback(address) for address, _ in new), sorted(new)
        assert {n["NodeManagerAddress"] for n in ray.nodes()} == {"127.0.0.1"}
    finally:
        ray.shutdown()


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    require("viser", "the viewer")
    from kinstack import viewer

    out = tmp_path_factory.mktemp("run")
    run_scenario("obstacle", out_dir=out, duration=0.5, plots=False)
    v = viewer.view(out, port=0, block=False, allow_origins=["https://proxy.example:8443"])
    yield v
    v.server.stop()


def handshake(v, origin):
    """Opens the viewer's websocket as a page of ``origin`` would (None: a client that sends no
    Origin); returns the first message, or the HTTP status the handshake was refused with."""
    import viser
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    try:
        with connect(f"ws://127.0.0.1:{v.port}", origin=origin, subprotocols=[f"viser-v{viser.__version__}"],
                     open_timeout=10, max_size=None) as ws:
            return ws.recv(timeout=10)
    except InvalidStatus as e:
        return e.response.status_code


@pytest.mark.parametrize("origin", ["http://evil.example", f"http://127.0.0.1:1", "null", "http://localhost.evil.example"])
def test_the_viewer_refuses_a_foreign_origin(served, origin):
    # A page of another site open in the user's browser used to read the whole scene (226 kB).
    assert handshake(served, origin) == 403


def test_the_viewer_serves_its_own_origin_and_origins_allowed_on_purpose(served):
    for origin in (f"http://127.0.0.1:{served.port}", f"http://localhost:{served.port}", "https://proxy.example:8443", None):
        message = handshake(served, origin)
        assert isinstance(message, bytes) and len(message) > 0, (origin, message)
