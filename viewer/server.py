"""What the playback viewer (:mod:`viewer.app`) and the live viewer (:mod:`viewer.live`) share:
the viser server itself, its address, and serving until Ctrl-C.

The server binds to ``mmet_mb.parameters.VIEWER_HOST`` (127.0.0.1) and ``VIEWER_PORT`` by
default; any other address than a loopback one warns (the viewer has no authentication). A port
outside 0–65535 or an address this machine cannot bind is refused with one line before viser starts
(viser would fail in its thread and wait forever). A client sending a malformed websocket message is
closed by viser; the server logs that in one line instead of a traceback.
"""

from __future__ import annotations

import errno
import ipaddress
import logging
import socket
import time
import warnings

import viser

from mmet_mb.errors import ParameterError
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


PORT_RANGE = (0, 65535)


def check_address(host: str, port: int) -> None:
    """Refuse (one-line ParameterError) a port outside 0–65535 or a host this machine cannot bind.

    A port already in use is accepted: viser then serves on the next free one (the printed URL says
    which)."""
    low, high = PORT_RANGE
    if isinstance(port, bool) or not isinstance(port, int) or not low <= port <= high:
        raise ParameterError(f"--port {port} is outside the allowed range {low}–{high} (0: any free port)")
    try:
        addresses = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except (socket.gaierror, UnicodeError) as err:
        raise ParameterError(f"--host {host!r} is not an address or host name this machine knows "
                             f"({getattr(err, 'strerror', None) or err}); use e.g. {DEFAULT_HOST}") from None
    for family, kind, proto, _, address in addresses:
        with socket.socket(family, kind, proto) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as asyncio's server does
            try:
                probe.bind(address)
            except OSError as err:
                if err.errno == errno.EADDRINUSE:
                    continue
                raise ParameterError(f"--host {host} --port {port}: cannot listen there ({err.strerror or err}); "
                                     f"--host must be an address of this machine, e.g. {DEFAULT_HOST}") from None


class _OneLineHandlerErrors(logging.Filter):
    """websockets logs "connection handler failed" with the whole traceback when viser's handler
    raises on a malformed client message (and likewise a failed handshake); keep it to one line."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.exc_info and record.exc_info[1] is not None:
            err = record.exc_info[1]
            what = record.getMessage()
            if "handler failed" in what:
                what = "closed a client after a bad websocket message"
            detail = " ".join(str(err).split())[:200]
            record.msg, record.args = "viewer: %s (%s%s)", (what, type(err).__name__, f": {detail}" if detail else "")
            record.exc_info = record.exc_text = None
        return True


_ONE_LINE = _OneLineHandlerErrors()


def make_server(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT) -> viser.ViserServer:
    """A quiet viser server; port 0 picks a free port (read it back with ``get_port()``)."""
    check_address(host, port)
    logging.getLogger("websockets.server").addFilter(_ONE_LINE)    # a set: adding it again is a no-op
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
