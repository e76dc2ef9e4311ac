"""A free local TCP port for tests that need an address nobody listens on."""

from __future__ import annotations

import socket


def free_port(first: int) -> int:
    """The first port in [first, first + 100) that 127.0.0.1 can bind.

    Ports below the ephemeral range, so a connect to it cannot hit its own source port;
    each test file passes its own ``first`` so files on parallel workers do not collide.
    """
    for port in range(first, first + 100):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError(f"no free port in {first}..{first + 99}")
