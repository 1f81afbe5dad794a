"""Stored reference results: the end values of every model at Tn = 1.01, kept in a file and compared at
1e-12 relative, the way Exudyn's own test suite keeps its stored results.

The file ``tests/data/reference_Tn1.01.json`` is written by this module::

    python tests/reference_results.py --write

Write it only deliberately: a change of the code that moves these numbers must update the file in a
commit of its own that says which change moved them, and by how much (the ``--diff`` option prints that).

History (newest last):
- 2026-12-15: first recorded, before the core redesign (issue 11); code at commit 1a213fa.
- 2026-12-15: flexible models only (issue 15): the rotor's gravity on 4 points (gravity.torque_gravity_points)
  and the sparse / per-body mass-matrix solve; end values moved by round-off amplified over Tn = 1.01:
  ≤ 4e-10 relative in axial deflections and stress, ≤ 2e-8 in E_elastic and E_dissipated, ψ ≤ 5e-11 rad;
  rigid models unchanged.
- 2026-12-15: the rigid models' reduced gravity set (issue 15, builders/axial_gravity.py): cylindrical_mmet
  and rigid_mmet moved by round-off (≤ 1.7e-14 relative); the release run's facility Δv, zero by physics,
  from 1.6e-12 to 2.8e-12 m/s. Regenerated on top of the flexible change above, with the control instant's
  arithmetic on Python floats (control/loop.py): discrete_flexible+fsmc moved by round-off amplified over
  Tn = 1.01 (u_ctrl 2.5e-11, W_reel 4.2e-11, axial ≤ 2.5e-10, E_dissipated 2.0e-8 relative).
- 2026-12-15: the rigid models' gravity set on 7 points (the transverse moments' isotropic part shifted off):
  cylindrical_mmet and rigid_mmet ≤ 2.8e-14 relative; the release run's facility Δv (zero by physics)
  2.8e-12 → 1.0e-12 m/s.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ORBITS = 1.01
PATH = Path(__file__).parent / "data" / "reference_Tn1.01.json"

# End values recorded for every run that has them (quantities a model lacks are absent).
QUANTITIES = ("psi", "psi_dot", "R", "theta", "alpha", "gamma", "axial_P1", "axial_P2", "L1", "torsion_P1",
              "pendular_xy_P1", "pendular_zy_P1", "stress_max", "E_kin", "E_grav", "E_elastic", "W_motor",
              "E_dissipated", "W_reel", "u_ctrl", "L_cmd")
# The energy audit A = E_kin + E_grav + E_elastic − W_motor + E_dissipated − W_reel, recomputed here from the
# recorded terms (independently of mmet_mb's own audit code).
AUDIT_SIGNS = {"E_kin": 1.0, "E_grav": 1.0, "E_elastic": 1.0, "W_motor": -1.0, "E_dissipated": 1.0, "W_reel": -1.0}
RELEASE_BODIES = ("payload1", "payload2", "facility")
RELEASE_ELEMENTS = ("a_m", "e", "r_per_m", "r_apo_m", "argp_rad", "nu_rad", "period_s", "eps_J_kg", "h_m2_s",
                    "speed_m_s", "dv_m_s")

# Comparison: |x − x_ref| ≤ RTOL·max(|x_ref|, floor). The floor keeps quantities that are zero by symmetry
# (alpha in the orbital plane, a Δv's radial part) from demanding agreement below round-off: 1e-12 of one
# unit of the quantity (1e-12 rad, 1e-12 m, 1e-12 J, ...), far below any physical effect.
RTOL = 1e-12


def floor(name: str) -> float:
    if name.startswith(("E_", "W_", "audit")):
        return 1.0          # J
    if name.endswith(("eps_J_kg",)):
        return 1.0          # J/kg
    if name.startswith("psi_dot") or name.endswith("speed_m_s") or name.endswith("dv_m_s"):
        return 1e-3         # rad/s, m/s: far below the values they sit beside
    return 1.0              # rad, m, Pa, s, 1


def _end_values(ds) -> dict[str, float]:
    out = {}
    for name in QUANTITIES:
        if name in ds and ds[name].dims == ("t",):
            out[name] = float(ds[name].values[-1])
    terms = [name for name in AUDIT_SIGNS if name in out]
    if "E_kin" in terms:
        out["audit"] = math.fsum(AUDIT_SIGNS[name] * out[name] for name in terms)
    out["t_end"] = float(ds["t"].values[-1])
    return out


def runs():
    """(name, function returning the run's dataset) for every model, one controlled and one release run."""
    from mmet_mb import MODELS, Parameters, build, simulate

    def model_run(model: str):
        return lambda: simulate(build(model, Parameters()), orbits=ORBITS, progress=False).ds

    def controlled():
        p = Parameters()
        p.control.controller = "fsmc"
        return simulate(build("discrete_flexible", p), orbits=ORBITS, progress=False).ds

    def release():
        from mmet_mb.release import ReleaseWhen, simulate_with_release
        return simulate_with_release("rigid_mmet", Parameters(), orbits=ORBITS,
                                     release=ReleaseWhen(psi=0.0, theta_window=(-math.pi / 2, math.pi / 2),
                                                         pick="nearest"),
                                     after_orbits=0.2, progress=False).ds

    items = [(m, model_run(m)) for m in MODELS]
    items += [("discrete_flexible+fsmc", controlled), ("rigid_mmet+release", release)]
    return items


def values_of(name: str, ds) -> dict[str, float]:
    out = _end_values(ds)
    if name.endswith("+release"):
        out["release_time_s"] = float(ds.attrs["release_time_s"])
        # The spin observables end at the cut (NaN after it): record them at the last sample before it.
        before = ds.isel(t=int((ds["t"].values <= out["release_time_s"]).sum()) - 1)
        for name in ("psi", "psi_dot", "alpha", "gamma"):
            out[f"{name}_at_release"] = float(before[name].values)
        for body in RELEASE_BODIES:
            for element in RELEASE_ELEMENTS:
                key = f"release_{body}_{element}"
                out[key] = float(ds.attrs[key])
    return out


def compute(only: list[str] | None = None) -> dict[str, dict[str, float]]:
    return {name: values_of(name, run()) for name, run in runs() if only is None or name in only}


def compare(ref: dict[str, float], new: dict[str, float]) -> list[str]:
    """Lines naming every quantity outside the tolerance (or missing on either side)."""
    bad = []
    for key in sorted(set(ref) | set(new)):
        if key not in ref or key not in new:
            bad.append(f"{key}: only in {'the reference' if key in ref else 'this run'}")
            continue
        x, x_ref = new[key], ref[key]
        tol = RTOL * max(abs(x_ref), floor(key))
        if math.isnan(x) and math.isnan(x_ref):
            continue        # absent after a release in both
        if not abs(x - x_ref) <= tol:
            bad.append(f"{key}: {x!r} vs reference {x_ref!r} (difference {x - x_ref:.3g}, tolerance {tol:.3g})")
    return bad


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write", action="store_true", help="record the reference file anew")
    ap.add_argument("--diff", action="store_true", help="print the differences against the stored file")
    args = ap.parse_args(argv)
    values = compute()
    if args.diff and PATH.exists():
        stored = json.loads(PATH.read_text())["runs"]
        for name, v in values.items():
            for line in compare(stored.get(name, {}), v):
                print(f"{name}: {line}")
    if args.write:
        PATH.parent.mkdir(parents=True, exist_ok=True)
        PATH.write_text(json.dumps({"orbits": ORBITS, "rtol": RTOL, "runs": values}, indent=1, sort_keys=True) + "\n")
        print(f"wrote {PATH}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    sys.exit(main())
