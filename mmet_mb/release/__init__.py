"""Payload release: cut both tether sub-spans at a chosen moment and follow every body onto its new orbit.

``simulate_with_release(model, params, orbits, release=..., after_orbits=...)`` runs in three phases:

A. *Search* (only for a :class:`ReleaseWhen` condition). The model is simulated with an ``on_chunk``
   watcher. The first sample interval in which ψ of the chosen payload crosses its target (mod 2π,
   either direction) with the true anomaly θ (mod 2π) inside the window is located, and the event time
   t* is estimated by cubic Hermite interpolation of ψ with ψ and ψ̇ at both samples (and θ likewise
   from θ̇ = (r × v)·n/r²). The run then stops (with ``pick="nearest"``: once θ has left the window
   again, taking the crossing of that pass nearest the window's centre).
B. *Approach.* The same scene is rebuilt and simulated to exactly t* (the sample grid is the same, so
   the trajectory is identical up to the last whole sample; the last interval is a partial one ending
   at t*). For long runs phase A leaves restart checkpoints behind (the last one before the event
   interval) and phase B resumes from it, bit-identically (RK44), instead of starting again at t = 0.
   The condition is re-checked on the exact state read from the Exudyn system; if the residual in ψ
   exceeds ``psi_tolerance_rad`` one Newton (secant-slope) step t** = t* − Δψ/ψ̇ is taken and phase B
   repeated once to t**.
C. *Free flight.* Every body becomes its own free body under central gravity
   (:mod:`mmet_mb.builders.free_flight`), started with its position, velocity, orientation and angular
   velocity at the release, and is simulated for ``after_orbits``, in the same environment (J2, drag:
   :mod:`mmet_mb.environment`; the cut tether's mass points fly as points without drag).

``ReleaseAt(time_s=T)`` skips phase A (T = 0 releases the initial state).

**The returned Results** cover pre- and post-release on one time axis: ``t`` and ``t_pose`` run
continuously through the release (the release instant is the last pre-release sample; the free
flight's own first sample there, the same state, is dropped so the coordinates stay strictly
increasing). After the release:

* ``R``, ``theta``, ``r_com``, ``v_com``, ``E_kin``, ``E_grav``, ``H`` continue (CoM and totals of all
  bodies); accumulated ``W_*`` (motor, reel work) and ``E_dissipated`` stay at their release values
  (``W_drag`` goes on accumulating in the free flight),
  powers ``P_*`` and ``E_elastic`` are 0 (no motor, no tether: the strain energy at the cut leaves the
  model, so the energy audit steps by E_elastic there);
* observables that need the tether (``psi``, ``psi_dot``, ``alpha``, ``gamma``, ``L1``, tensions, …)
  are NaN, and so is ``tether_position``;
* ``body_position``/``body_quaternion`` keep every body; a massless body (the dumbbell hub marker)
  follows the CoM of the flying bodies with its release orientation;
* ``eps_payload1``, ``h_payload1``, ``eps_payload2``, ``h_payload2``, ``eps_facility``, ``h_facility``
  (on ``t``, whole run): the two-body specific energy ½v² − μ/r (J/kg) and the magnitude of the
  specific angular momentum |r × v| (m²/s) of each payload's CoM and of the facility's CoM (every
  non-payload body). Osculating before the release, constant after it for a payload (to 1e-9 over an
  orbit: tests/test_release.py).

The release summary is in flat attributes (they survive NetCDF), see :func:`release_summary` and
:func:`release_table`: ``release_time_s``, ``release_orbits``, ``release_kind``, ``release_condition``,
``release_psi_rad``, ``release_psi_residual_rad``, ``release_theta_rad``, …, and per body
``X`` ∈ {``system``, ``payload1``, ``payload2``, ``facility``}: ``release_X_a_m``, ``_e``, ``_r_per_m``,
``_r_apo_m``, ``_i_rad``, ``_raan_rad``, ``_argp_rad``, ``_nu_rad``, ``_period_s``, ``_eps_J_kg``,
``_h_m2_s``, ``_mass_kg``, ``_speed_m_s``; for payloads and facility also ``_dv_m_s`` and its components
``_dv_radial_m_s``, ``_dv_along_m_s``, ``_dv_normal_m_s``. ``system`` is the whole system's CoM just
before the cut: the pre-release orbit, against whose velocity Δv is measured (local frame at the
system CoM: radial out, along-track = normal × radial, normal = orbit normal). Re-entry:
``release_perigee_floor_m`` (Earth radius + 100 km), ``release_lowest_perigee_m``,
``release_lowest_perigee_body`` and ``release_reentry_bodies`` (comma-separated, "" when none; a
:class:`ReentryWarning` is issued otherwise; every flying body is checked, tether mass points too).
The event search: ``release_hermite_estimate_s``, ``release_hermite_residual_rad`` (ψ residual of the
Hermite estimate), ``release_refined``, ``release_sample_interval_start_s``/``_end_s``,
``release_resumed_from_s`` (phase B's checkpoint time, 0: from the start). The free flight:
``after_orbits``, ``after_step_s``, ``after_sample_interval_s``, ``after_status``,
``after_surface_crossings`` (``"payload2@12345.6s"``: bodies whose pose samples went below the Earth's
surface, "" when none; they fly on as points through the Earth, nothing models an impact).
``release_rows`` lists the table's rows.

**Breaks** (``tether.break_at_strength = true``): :func:`simulate_with_breaks` runs a model; a sub-span whose
stress exceeds the strength breaks there, its payload flies free and the run goes on (:mod:`.breaks`).

Condition syntax for the CLI (``mmet-mb run --release-when``), see :func:`parse_release_when`:
``"psi=0,theta=-0.2:0.2"`` with optional ``payload=2``, ``not_before=SECONDS`` and
``pick=first|nearest``; values in rad and s, ``pi`` allowed (``theta=-pi/4:pi/4``).
"""

from .breaks import simulate_with_breaks
from .condition import ReleaseAt, ReleaseNotFound, ReleaseWhen, in_window, parse_release_when
from .cut import release_bodies
from .phases import simulate_with_release
from .search import hermite_crossing
from .summary import ReentryWarning, release_summary, release_table, summarise_release

__all__ = ["ReleaseAt", "ReleaseWhen", "ReleaseNotFound", "ReentryWarning", "simulate_with_release", "simulate_with_breaks",
           "parse_release_when", "release_bodies", "summarise_release", "release_summary", "release_table",
           "hermite_crossing", "in_window"]
