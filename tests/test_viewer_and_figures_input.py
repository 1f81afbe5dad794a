"""Bad input to `mmet-mb view`, `live` and `figures` (issue 13's table): a bad port or host is refused in
one line and the process exits; a malformed websocket message costs one log line, not a traceback;
`figures` refuses a damaged file before writing anything and names the figures it could not draw.

The CLI runs in a subprocess with a timeout where the failure was a hang; a hang fails the test.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from mmet_mb.cli import main
from viewer_support import make_results_dataset, write_results_file

pytestmark = pytest.mark.timeout(120)

HANG_S = 60.0      # far above the ~3 s the CLI needs to start and refuse; a hang ends here


def _cli(*args: str, timeout: float = HANG_S) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mmet_mb.cli", *args], capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)


def _one_error_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    return lines[0]


@pytest.fixture
def results_file(tmp_path):
    return write_results_file(tmp_path / "run.nc", orbits=0.02)


# --- view / live: port and host --------------------------------------------------------------------

@pytest.mark.parametrize("command, port", [("view", "99999"), ("view", "-5"), ("live", "70000")])
def test_a_port_outside_0_65535_is_refused_in_one_line_and_the_process_exits(results_file, command, port):
    args = ["view", str(results_file)] if command == "view" else ["live", "--model", "rigid_mmet", "--orbits", "0.01"]
    done = _cli(*args, "--port", port)        # a hang raises TimeoutExpired
    assert done.returncode == 2
    line = _one_error_line(done.stderr)
    assert f"--port {port}" in line and "0–65535" in line


def _can_bind(host: str) -> bool:
    try:
        with socket.socket() as probe:
            probe.bind((host, 0))
        return True
    except OSError:
        return False


def test_a_host_that_is_not_an_address_of_this_machine_is_refused_and_the_process_exits(results_file):
    host = "10.255.255.1"       # a private address no interface here has (checked just below)
    if _can_bind(host):
        pytest.skip(f"{host} is an address of this machine")
    done = _cli("view", str(results_file), "--host", host, "--port", "0")
    assert done.returncode == 2
    line = _one_error_line(done.stderr)
    assert f"--host {host}" in line and "cannot listen" in line
    done = _cli("view", str(results_file), "--host", "no-such-host.invalid", "--port", "0")   # RFC 6761: never resolves
    assert done.returncode == 2 and "--host 'no-such-host.invalid'" in _one_error_line(done.stderr)


# --- the server and a bad websocket message ----------------------------------------------------------

def _restore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)     # a backgrounded shell leaves SIGINT ignored


def test_a_bad_websocket_message_closes_that_client_and_logs_one_line(results_file):
    import msgspec.msgpack
    import viser
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    server = subprocess.Popen([sys.executable, "-m", "mmet_mb.cli", "view", str(results_file), "--port", "0"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                              preexec_fn=_restore_sigint)
    try:
        deadline = time.monotonic() + HANG_S
        url = None
        while url is None and time.monotonic() < deadline:
            line = server.stdout.readline()
            assert line, "the viewer exited before serving"
            if "mmet-mb viewer: http://" in line:
                url = line.split()[2]
        port = int(url.rsplit(":", 1)[1])
        bad_messages = [b"\x93garbage",                                             # not MessagePack
                        "a text frame",                                            # viser expects binary
                        msgspec.msgpack.encode({"type": "ViewerCameraMessage", "wxyz": 3})]   # wrong field type
        for message in bad_messages:
            with connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"],
                         max_size=None) as ws:
                ws.send(message)
                with pytest.raises(ConnectionClosed):
                    while True:
                        ws.recv(timeout=30)
        server.send_signal(signal.SIGINT)
        _, stderr = server.communicate(timeout=HANG_S)
    finally:
        if server.poll() is None:
            server.kill()
            server.communicate()
    assert server.returncode == 0
    assert "Traceback" not in stderr
    logged = [line for line in stderr.splitlines() if line.strip()]
    assert len(logged) == len(bad_messages), stderr
    assert all(line.startswith("viewer: closed a client after a bad websocket message (") for line in logged)
    assert "DecodeError" in logged[0] and "AssertionError" in logged[1] and "TypeError" in logged[2]


# --- figures --------------------------------------------------------------------------------------------

def test_figures_refuse_a_damaged_parameters_attribute_before_writing_anything(tmp_path, capsys):
    good = write_results_file(tmp_path / "good.nc", orbits=0.02)
    ds = make_results_dataset(orbits=0.02)
    ds.attrs["parameters_toml"] = "[orbit\nperigee_radius_m = = 6.89e6"      # broken TOML
    ds.to_netcdf(tmp_path / "damaged.nc")
    out = tmp_path / "figs"
    assert main(["figures", str(good), str(tmp_path / "damaged.nc"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    line = _one_error_line(err)
    assert "damaged.nc" in line and "parameters_toml" in line
    assert not out.exists()              # not even the first (good) file's figures


def test_figures_name_what_they_skip_for_missing_variables(tmp_path, capsys):
    ds = make_results_dataset(orbits=0.02, controller=True)
    assert "R" in ds and "L1" in ds and "u_ctrl" in ds
    ds.drop_vars(["R", "L1"]).to_netcdf(tmp_path / "thin.nc")
    out = tmp_path / "figs"
    assert main(["figures", str(tmp_path / "thin.nc"), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    written = {os.path.basename(p) for p in captured.out.split()}
    assert not any(name.endswith(("_R.png", "_L_ratio.png")) for name in written)
    assert any(name.endswith("_psi.png") for name in written) and any(name.endswith("_u_ctrl.png") for name in written)
    line = _one_error_line(captured.err)
    assert "thin.nc" in line and "skipped 2" in line
    assert "R;" in line and "L_ratio (needs L1)" in line


def test_figures_say_a_directory_is_a_directory(tmp_path, capsys):
    assert main(["figures", str(tmp_path), "--out", str(tmp_path / "figs")]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert str(tmp_path) in line and "is a directory" in line and "does not exist" not in line


def test_figure_set_runs_a_damaged_cached_run_again(tmp_path):
    """`figures --all` reuses its cached runs; one whose parameters_toml is damaged is simulated again
    (truth: a fresh run of the same model and parameters, bit-identical) instead of a TOML traceback."""
    import xarray as xr

    from mmet_mb import Parameters
    from mmet_mb.figures.figure_set import cached_run
    first = cached_run("dumbbell_tether", Parameters(), 0.01, tmp_path)
    (path,) = tmp_path.glob("*.nc")
    ds = xr.load_dataset(path)
    ds.attrs["parameters_toml"] = "[tether\nlength_m = = 1"
    ds.to_netcdf(path)
    again = cached_run("dumbbell_tether", Parameters(), 0.01, tmp_path)
    assert again.params == Parameters()
    np.testing.assert_array_equal(again["psi"].values, first["psi"].values)
