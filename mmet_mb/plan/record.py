"""A plan on paper: the achieved values read from a release run, the ``plan_*`` attributes and the table.

Attributes (flat, they survive NetCDF): ``plan_model``, ``plan_targets`` ("payload1.apogee_km=12000;…"),
``plan_met`` (1/0), ``plan_note``, ``plan_torque_Nm``, ``plan_spinup_start_s``, ``plan_spinup_s``
(duration D), ``plan_release_payload``, ``plan_release_psi_rad``, ``plan_release_theta_centre_rad``,
``plan_release_pass``, ``plan_simulations`` (the search's rigid runs plus the release run that checks
them; the verify run not counted), ``plan_cpu_s`` (CPU time of the same), per target ``plan_target_<body>_<element>``, ``plan_achieved_…``, ``plan_residual_…``,
with a verify model ``plan_verify_model``, ``plan_verify_<body>_<element>``, ``plan_verify_miss_…``, and
``plan_baseline_<body>_eps_J_kg``: the specific energy the same release would give without any spin-up.
"""

from __future__ import annotations

import math

from .targets import ELEMENTS, PAYLOADS


def achieved_from_release(attrs: dict) -> dict:
    """``"payload1.apogee_km"`` → value, every target element of both payloads, from release_* attributes."""
    out = {}
    for body in PAYLOADS:
        g = lambda k: float(attrs[f"release_{body}_{k}"])  # noqa: E731
        out.update({f"{body}.apogee_km": g("r_apo_m") / 1e3, f"{body}.perigee_km": g("r_per_m") / 1e3,
                    f"{body}.period_s": g("period_s"), f"{body}.c3_km2_s2": 2.0 * g("eps_J_kg") / 1e6,
                    f"{body}.argp_deg": math.degrees(g("argp_rad")) % 360.0})
    return out


def _name(key: str) -> str:
    return key.replace(".", "_")


def plan_attrs(plan) -> dict:
    s, w = plan.schedule, plan.where
    out = {"plan_model": plan.results.model, "plan_targets": ";".join(f"{t.key}={t.value:.12g}" for t in plan.targets),
           "plan_met": int(plan.met), "plan_note": plan.note, "plan_torque_Nm": s.torque_Nm,
           "plan_spinup_start_s": s.on_s, "plan_spinup_s": s.duration_s, "plan_release_payload": w.payload,
           "plan_release_psi_rad": w.psi, "plan_release_theta_centre_rad": w.theta_centre,
           "plan_release_pass": w.index, "plan_simulations": plan.simulations, "plan_cpu_s": plan.cpu_s}
    for t in plan.targets:
        out[f"plan_target_{_name(t.key)}"] = t.value
        out[f"plan_achieved_{_name(t.key)}"] = plan.achieved[t.key]
        out[f"plan_residual_{_name(t.key)}"] = plan.residuals[t.key]
        if plan.verify_model:
            out[f"plan_verify_{_name(t.key)}"] = plan.verify_achieved[t.key]
            out[f"plan_verify_miss_{_name(t.key)}"] = t.residual({t.element: plan.verify_achieved[t.key]})
    if plan.verify_model:
        out["plan_verify_model"] = plan.verify_model
    if plan.baseline is not None:         # ε = C3 / 2 of the same release without spin-up (rigid search model)
        for body in PAYLOADS:
            out[f"plan_baseline_{body}_eps_J_kg"] = 0.5e6 * plan.baseline.elements[body]["c3_km2_s2"]
    return out


def plan_targets(attrs: dict) -> dict:
    """The targets a results file's plan asked for: ``"payload1.apogee_km"`` → value ({} without a plan)."""
    text = str(attrs.get("plan_targets", ""))
    return {k: float(v) for k, _, v in (item.partition("=") for item in text.split(";") if item)}


def plan_table(plan) -> str:
    """The plan, each target against what the release run achieved, the orbits and the motor work."""
    a = plan.results.ds.attrs
    s = plan.schedule
    lines = [f"Plan on {a['plan_model']} ({plan.simulations} simulations, {plan.cpu_s:.1f} s CPU to plan and check): "
             + ("targets met" if plan.met else "NOT met: " + (plan.note or "closest point"))]
    lines.append(f"  spin-up: {s.torque_Nm:.6g} N m from t = {s.on_s:.6g} s for {s.duration_s:.6g} s "
                 f"({s.duration_s / plan.results.params.orbit.period_s:.4f} T), then coasting")
    lines.append(f"  release: payload {plan.where.payload} at ψ = {plan.where.psi:.4g} rad, t = {a['release_time_s']:.6f} s "
                 f"(Tn = {a['release_orbits']:.6f}), θ = {a['release_theta_rad']:.6f} rad, ψ residual "
                 f"{a['release_psi_rad']:.2e} rad, ψ̇ = {a['release_psi_dot_rad_s']:.6e} rad/s")
    lines.append(f"  motor work W_motor = {float(plan.results['W_motor'].values[-1]):.6e} J")
    head = f"  {'target':<22} {'asked':>14} {'achieved':>14} {'residual':>12} {'tolerance':>10}"
    if plan.verify_model:
        head += f" {plan.verify_model + ' (miss)':>30}"
    lines += [head]
    for t in plan.targets:
        unit = ELEMENTS[t.element][0]
        row = (f"  {t.key + ' [' + unit + ']':<22} {t.value:>14.6f} {plan.achieved[t.key]:>14.6f} "
               f"{plan.residuals[t.key]:>12.4g} {t.tolerance:>10.4g}")
        if plan.verify_model:
            v = plan.verify_achieved[t.key]
            row += f" {v:>16.6f} ({t.residual({t.element: v}):+.4g})"
        lines.append(row)
    lines.append(f"  {'orbit':<10} {'r_per km':>12} {'r_apo km':>12} {'period s':>12} {'ω deg':>9} {'Δv m/s':>9}")
    for key in ("system", "payload1", "payload2", "facility"):
        g = lambda k: a.get(f"release_{key}_{k}", math.nan)  # noqa: E731
        label = "before" if key == "system" else key
        lines.append(f"  {label:<10} {g('r_per_m') / 1e3:>12.3f} {g('r_apo_m') / 1e3:>12.3f} {g('period_s'):>12.1f} "
                     f"{math.degrees(g('argp_rad')) % 360:>9.3f} {g('dv_m_s'):>9.3f}")
    return "\n".join(lines)
