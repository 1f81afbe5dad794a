"""What several subcommands share: the parameters of a run, the --out check, the release options."""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError


def parameters_from(args):
    """The Parameters of --params, each --set, --controller and --beta, in that order."""
    from ..parameters import Parameters, set_parameter
    params = Parameters.from_toml(args.params) if args.params else Parameters()
    for item in args.set or []:
        key, sep, value = item.partition("=")
        if not sep:
            raise ParameterError(f"--set {item!r} must look like section.key=value")
        set_parameter(params, key.strip(), value.strip())
    if getattr(args, "controller", None):
        set_parameter(params, "control.controller", args.controller)
    if getattr(args, "beta", None) is not None:
        if params.control.controller != "fsmc":
            raise ParameterError("--beta weights the hybrid controller: use it with --controller fsmc")
        set_parameter(params, "control.beta", args.beta)
    return params


def check_output(path: Path) -> None:
    if path.exists() and path.is_dir():
        raise ParameterError(f"--out {path} is a directory; give a file name such as run.nc")
    if path.suffix != ".nc":
        raise ParameterError(f"--out {path} must end in .nc (NetCDF)")


def release_of(args) -> tuple:
    """(release, orbits to search) of --release-at-time / --release-when (None: no release asked for)."""
    from ..release import ReleaseAt, parse_release_when
    if args.release_at_time is not None:
        return ReleaseAt(args.release_at_time), None      # --orbits is not used
    if args.release_when is not None:
        return parse_release_when(args.release_when), args.orbits
    return None, args.orbits
