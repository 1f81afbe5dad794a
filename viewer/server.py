"""What the playback viewer (:mod:`viewer.app`) and the live viewer (:mod:`viewer.live`) share:
the viser server itself, its address, and serving until Ctrl-C.

The server binds to ``mmet_mb.parameters.VIEWER_HOST`` (127.0.0.1) and ``VIEWER_PORT`` by
default; any other address than a loopback one warns (the viewer has no authentication).
"""

from __future__ import annotations

import ipaddress
import time
import warnings

import viser

from mmet_mb.parameters import VIEWER_HOST as DEFAULT_HOST
from mmet_mb.parameters import VIEWER_PORT as DEFAULT_PORT


class NonLoopbackHostWarning(UserWarning):
    """The viewer was bound to an address other machines can reach (it has no authentication)."""


def is_loopback(host: str) -> bool:
    if host in ("localhost", "localhost.localdomain"):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name other than localhost: assume reachable


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> viser.ViserServer:
    """A quiet viser server; port 0 picks a free port (read it back with ``get_port()``)."""
    if not is_loopback(host):
        warnings.warn(f"viewer: listening on {host}, reachable from other machines; the viewer has no "
                      "authentication (use --host 127.0.0.1 to keep it local)", NonLoopbackHostWarning, stacklevel=3)
    server = viser.ViserServer(host=host, port=port, verbose=False)
    server.gui.configure_theme(dark_mode=False, show_share_button=False)  # dark mode breaks uPlot x-ranges
    server.gui.main_panel.dock_right()  # plots dock left: the 3D view keeps the middle uncovered
    return server


def server_url(server: viser.ViserServer) -> str:
    """The address a local browser opens (a wildcard bind is reached through 127.0.0.1)."""
    host = server.get_host()
    host = "127.0.0.1" if host in ("0.0.0.0", "") else host
    return f"http://{host}:{server.get_port()}"


def serve_forever(close) -> None:
    """Block until Ctrl-C, then call ``close``."""
    try:
        while True:
            time.sleep(3600.0)
    except KeyboardInterrupt:
        pass
    finally:
        close()
