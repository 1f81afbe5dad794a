"""Parameters of an MMET scene: one place for every default, with units, TOML I/O and validation.

Values from the thesis (Chen 2010, ch. 1) are marked *thesis*; all others are *project defaults*
(docs/model.md §2), chosen for physical plausibility because the thesis' Appendix C is not available.
The control gains and why they are what they are: docs/model.md §5.5.
Every field's unit is in its metadata (``unit``) and in the field comment, with its allowed range.
Validation happens once, at the edge (:func:`mmet_mb.validation.validate`, rules in docs/model.md §2.6);
the core trusts a validated :class:`Parameters`. Reading TOML and ``section.key`` settings:
:mod:`mmet_mb.parameter_input`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import tomli_w

from .orbit import period as kepler_period
from .parameter_input import RETIRED_PARAMETERS, field_of, load_dict, parse_toml, read_toml, set_parameter
from .validation import check_number, validate

INF = math.inf
REENTRY_MARGIN_M = 100e3   # lowest safe perigee altitude: the start orbit's check and the released bodies' re-entry check
# The viewers' server address: this machine only, since the viewer has no authentication.
VIEWER_HOST = "127.0.0.1"
VIEWER_PORT = 8080


def _p(default, unit: str, low=None, high=None, *, low_open=False, high_open=False, choices=None, doc=""):
    """A dataclass field carrying its unit and allowed range for :func:`validate`."""
    meta = dict(unit=unit, low=low, high=high, low_open=low_open, high_open=high_open, choices=choices, doc=doc)
    if isinstance(default, list):
        return field(default_factory=lambda: list(default), metadata=meta)
    return field(default=default, metadata=meta)


@dataclass
class OrbitParams:
    """Central body and the Kepler orbit of the system's centre of mass at t = 0."""

    gravitational_constant: float = _p(6.6742e-11, "m^3/(kg s^2)", 0, None, low_open=True, doc="thesis")
    earth_mass_kg: float = _p(5.975e24, "kg", 0, None, low_open=True, doc="gives mu = 3.98783e14")
    earth_radius_m: float = _p(6.371e6, "m", 0, None, low_open=True)
    perigee_radius_m: float = _p(6.89e6, "m", 0, None, low_open=True, doc="thesis")
    eccentricity: float = _p(0.2, "1", 0, 1, high_open=True, doc="thesis")
    inclination_rad: float = _p(0.0, "rad", 0, math.pi)
    raan_rad: float = _p(0.0, "rad", -2 * math.pi, 2 * math.pi)
    arg_perigee_rad: float = _p(0.0, "rad", -2 * math.pi, 2 * math.pi)
    true_anomaly_rad: float = _p(0.0, "rad", -2 * math.pi, 2 * math.pi, doc="initial; 0 = perigee passage")

    @property
    def mu(self) -> float:
        """Gravitational parameter G·M_E, m^3/s^2."""
        return self.gravitational_constant * self.earth_mass_kg

    @property
    def semi_major_axis_m(self) -> float:
        return self.perigee_radius_m / (1.0 - self.eccentricity)

    @property
    def apogee_radius_m(self) -> float:
        return self.semi_major_axis_m * (1.0 + self.eccentricity)

    @property
    def period_s(self) -> float:
        """Orbital period T = 2π sqrt(a^3/μ), s (thesis eq. 1.1.9)."""
        return kepler_period(self.semi_major_axis_m, self.mu)

    @property
    def mean_motion(self) -> float:
        """n = 2π/T, rad/s."""
        return 2.0 * math.pi / self.period_s

    @property
    def reentry_floor_m(self) -> float:
        """Lowest safe perigee radius: Earth radius + REENTRY_MARGIN_M (100 km), m."""
        return self.earth_radius_m + REENTRY_MARGIN_M


@dataclass
class PayloadParams:
    """Each of the two payloads: a solid cylinder, axis along the tether."""

    mass_kg: float = _p(1000.0, "kg", 0, None, low_open=True)
    radius_m: float = _p(1.0, "m", 0, None, low_open=True)
    length_m: float = _p(2.0, "m", 0, None, low_open=True)


@dataclass
class MotorParams:
    """The motor facility: a solid cylinder, axis along the spin axis, and its torque."""

    mass_kg: float = _p(5000.0, "kg", 0, None, low_open=True)
    radius_m: float = _p(2.0, "m", 0, None, low_open=True, doc="tether sub-spans attach at ±radius")
    length_m: float = _p(4.0, "m", 0, None, low_open=True)
    torque_Nm: float = _p(1e5, "N m", -1e9, 1e9, doc="constant motor torque about the spin axis")
    reaction: str = _p("external", "", choices=("external", "stator"),
                       doc="external: reacted outside the model; stator: a counter-rotating stator body")
    stator_inertia_ratio: float = _p(1.0, "1", 0, None, low_open=True,
                                     doc="stator spin inertia / spin inertia of the rotating assembly")
    bearing_frequency_Hz: float = _p(0.02, "Hz", 0, None, low_open=True,
                                     doc="natural frequency of the penalty bearing (stator mode)")


@dataclass
class TetherParams:
    """The two symmetric tether sub-spans (Spectra-2000-like hollow tube)."""

    length_m: float = _p(50e3, "m", 0, None, low_open=True, doc="unstretched length L0 of one sub-span")
    outer_radius_m: float = _p(5e-3, "m", 0, None, low_open=True)
    inner_radius_m: float = _p(2.5e-3, "m", 0, None, doc="0 for a solid tether")
    density_kg_m3: float = _p(970.0, "kg/m^3", 0, None)
    youngs_modulus_Pa: float = _p(113e9, "Pa", 0, None, low_open=True)
    shear_modulus_Pa: float = _p(43.5e9, "Pa", 0, None, low_open=True)
    tensile_strength_Pa: float = _p(3.0e9, "Pa", 0, None, low_open=True)
    damping_ratio: float = _p(0.02, "1", 0, 10, doc="ζ of every axial, torsional and pendular spring-damper")
    root_stiffness_Nm_rad: float = _p(1e7, "N m/rad", 0, None, doc="pendular clamp where a sub-span leaves the rotor")
    tension_only: bool = _p(False, "", doc="axial springs carry no compression (slack tether)")
    # Above the strength a run stops as "overstressed" (the default); true: the sub-span breaks there and
    # the run goes on with its payload flying free (docs/model.md §4; mmet_mb.release.simulate_with_breaks).
    break_at_strength: bool = _p(False, "", doc="true: an overstressed sub-span breaks and the run goes on")

    @property
    def area_m2(self) -> float:
        return math.pi * (self.outer_radius_m**2 - self.inner_radius_m**2)

    @property
    def line_density_kg_m(self) -> float:
        return self.density_kg_m3 * self.area_m2

    @property
    def subspan_mass_kg(self) -> float:
        return self.line_density_kg_m * self.length_m

    @property
    def axial_stiffness_N_m(self) -> float:
        """EA/L0 of one whole sub-span, N/m."""
        return self.youngs_modulus_Pa * self.area_m2 / self.length_m

    @property
    def polar_moment_m4(self) -> float:
        """J = π/2 (r_o^4 − r_i^4), m^4."""
        return 0.5 * math.pi * (self.outer_radius_m**4 - self.inner_radius_m**4)

    @property
    def area_moment_m4(self) -> float:
        """I = π/4 (r_o^4 − r_i^4), m^4."""
        return 0.25 * math.pi * (self.outer_radius_m**4 - self.inner_radius_m**4)


@dataclass
class DiscretisationParams:
    """Mass points per sub-span (thesis ch. 3.6, 5–7)."""

    points_per_subspan: int = _p(5, "1", 1, 1000)
    positions: list = _p([], "1", doc="optional fractional positions in (0, 1) along the sub-span; overrides equal spacing")
    inertia_factor: float = _p(1e-6, "1", 0, 1,
                               doc="thesis 'mass point inertia factor': transverse inertia = factor · m ℓ^2/12")


@dataclass
class InitialParams:
    """Initial attitude and spin of the tether relative to the local vertical."""

    psi_rad: float = _p(0.0, "rad", -2 * math.pi, 2 * math.pi, doc="in-plane angle from the local vertical")
    alpha_rad: float = _p(0.0, "rad", -math.pi / 2, math.pi / 2, low_open=True, high_open=True,
                          doc="out-of-plane angle; ±π/2 (along the orbit normal) leaves no spin plane")
    spin_rate_ratio: float = _p(5.0, "1", -1e4, 1e4, doc="ψ̇0 / n (relative to the local vertical)")


@dataclass
class SolverParams:
    """Time integration (explicit RK44 at a fixed step, docs/model.md §7.1) and output sampling."""

    max_step_s: float = _p(0.0, "s", 0, None, doc="0 = the model's default; the step divides the sample interval")
    samples_per_orbit: int = _p(400, "1", 4, 100000)
    pose_samples_per_orbit: int = _p(100, "1", 1, 100000, doc="coarser grid for body poses; divides samples_per_orbit")
    chunks_per_orbit: int = _p(5, "1", 1, 100000, doc="integration chunks (one solve each): progress, divergence checks, checkpoints, streaming")


@dataclass
class ControlParams:
    """Spin-up tracking by tether length (docs/model.md §5, thesis ch. 8–9).

    The gains are project defaults, tuned on the default ``discrete_flexible`` scenario over Tn = 1 and
    4.01 (docs/model.md §5.5, BENCHMARKS.md "Controller tuning"). The control laws take them as required
    arguments, so these are their only defaults. The first settings, K_e = 10 /rad and K_ec = 1000 s/rad,
    made the FLC chase the gravity-gradient ripple of ψ̇ (about ±3e-4 rad/s at twice the spin rate).
    It then drove the reel bang-bang at its rate limit and tracked worse than no control. K_ec = 20 s/rad
    fixes that, and K_e = 5 /rad gives a tracking time constant of a few hundred seconds. With
    Φ = 5e-4 rad/s the SMC boundary layer was no wider than that same ripple; Φ = 2e-3 rad/s keeps the
    ripple inside the layer, and λ = 0.01 /s sets the sliding time constant at 100 s. The skyhook's c0 is
    half the critical damping 2·sqrt(k·m_P) of one payload on one sub-span's spring k = EA/L0 with the
    default tether and payload (364.9 N s/m, rounded; c0/k ≈ 2.7 s).
    """

    controller: str = _p("none", "", choices=("none", "flc", "smc", "fsmc"),
                         doc="none: fixed length; flc: β = 1; smc: β = 0; fsmc: the weight beta")
    beta: float = _p(0.5, "1", 0, 1, doc="hybrid weight u = β u_FLC + (1 − β) u_SMC (fsmc only)")
    period_s: float = _p(1.0, "s", 0, None, doc="control period with zero-order hold; 0 = every step")
    rate_limit_m_s: float = _p(10.0, "m/s", 0, None, low_open=True, doc="reel rate limit |dL_cmd/dt|")
    length_bound_fraction: float = _p(0.05, "1", 0, 0.9, doc="|ΔL| ≤ fraction · L0")
    kappa: float = _p(1.02, "1", 0, 1e3, doc="reference spin-up factor over the nominal τ/I_nom (1e303 overflowed ψ_ref)")
    reference_offset_rad: float = _p(0.0, "rad", -3, 3,
                                     doc="ψ_ref(0) − ψ_in(0): start ahead of (> 0) or behind the reference")
    K_e: float = _p(5.0, "1/rad", 0, None, low_open=True, doc="FLC error gain onto the normalised universe")
    K_ec: float = _p(20.0, "s/rad", 0, None, low_open=True, doc="FLC change-in-error gain")
    K_u: float = _p(2500.0, "m", 0, None, low_open=True, doc="FLC output scale to ΔL")
    smc_lambda: float = _p(0.01, "1/s", 0, None, low_open=True, doc="sliding surface slope λ")
    smc_phi: float = _p(2e-3, "rad/s", 0, None, low_open=True, doc="boundary layer Φ")
    smc_K: float = _p(2500.0, "m", 0, None, doc="switching gain K")
    skyhook_c0: float = _p(365.0, "N s/m", 0, None, doc="skyhook damping coefficient c0 (half critical, see above)")


@dataclass
class EnvironmentParams:
    """The orbital environment beyond the point-mass field: J2 and atmospheric drag (docs/model.md §9).

    Both are off by default; off adds no Exudyn item at all. The J2 pole is the frame's +Z axis (the
    orbit's inclination is measured from it). J2 and its reference radius are the EGM-96/WGS-84 values
    (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, Table D-1 and eq. 8-41);
    the Earth's rotation rate is the IERS/WGS-84 ω_E.
    """

    j2: bool = _p(False, "", doc="apply the J2 zonal term")
    j2_coefficient: float = _p(1.08262668e-3, "1", 0, 1e-1, doc="J2")
    j2_reference_radius_m: float = _p(6378136.3, "m", 0, None, low_open=True,
                                      doc="reference radius of the J2 coefficient (not orbit.earth_radius_m)")
    drag: bool = _p(False, "", doc="apply atmospheric drag")
    atmosphere: str = _p("exponential", "", choices=("exponential",),
                         doc="exponential: Vallado (2013) Table 8-4 of base altitudes, densities, scale heights")
    drag_coefficient: float = _p(2.2, "1", 0, 10, doc="C_D")
    earth_rotation_rad_s: float = _p(7.2921159e-5, "rad/s", -1e-3, 1e-3,
                                     doc="the atmosphere co-rotates with the Earth about +Z; drag acts on the relative velocity")


@dataclass
class Parameters:
    """All parameters of a scene. Build with defaults, then change what you need."""

    orbit: OrbitParams = field(default_factory=OrbitParams)
    payload: PayloadParams = field(default_factory=PayloadParams)
    motor: MotorParams = field(default_factory=MotorParams)
    tether: TetherParams = field(default_factory=TetherParams)
    discretisation: DiscretisationParams = field(default_factory=DiscretisationParams)
    initial: InitialParams = field(default_factory=InitialParams)
    solver: SolverParams = field(default_factory=SolverParams)
    control: ControlParams = field(default_factory=ControlParams)
    environment: EnvironmentParams = field(default_factory=EnvironmentParams)

    # -- I/O --------------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, dict[str, Any]]:
        return dataclasses.asdict(self)

    def to_toml(self) -> str:
        return tomli_w.dumps(self.to_dict())

    def save_toml(self, path: str | Path) -> None:
        Path(path).write_text(self.to_toml(), encoding="utf-8")

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "Parameters":
        """Build from nested dicts (missing entries keep their defaults); validates."""
        return load_dict(cls(), data)

    @classmethod
    def from_toml(cls, path: str | Path) -> "Parameters":
        return cls.from_dict(read_toml(path, "parameter file"))

    @classmethod
    def from_toml_string(cls, text: str) -> "Parameters":
        return cls.from_dict(parse_toml(text))


_SECTION_CLASSES = {f.name: f.default_factory for f in dataclasses.fields(Parameters)}


def check_range(dotted: str, value: float, name: str | None = None) -> float:
    """``value`` as a float if it is in the allowed range of parameter ``dotted`` (``"control.K_e"``), else a
    one-line ParameterError. ``name`` is what the message calls the value (default ``dotted``): a class
    that takes a parameter as an argument checks it here, against the one stated range."""
    section_name, _, key = dotted.partition(".")
    f = field_of(_SECTION_CLASSES[section_name], key, section_name)
    check_number(name or dotted, float(value), f.metadata)
    return float(value)


def subspan_positions(p: Parameters) -> list[float]:
    """Fractional positions (0, 1) of the mass points along a sub-span: the user's list or equal spacing."""
    if p.discretisation.positions:
        return list(p.discretisation.positions)
    n = p.discretisation.points_per_subspan
    return [(i + 1) / (n + 1) for i in range(n)]


__all__ = ["Parameters", "OrbitParams", "PayloadParams", "MotorParams", "TetherParams", "DiscretisationParams",
           "InitialParams", "SolverParams", "ControlParams", "EnvironmentParams", "REENTRY_MARGIN_M",
           "RETIRED_PARAMETERS", "VIEWER_HOST", "VIEWER_PORT", "check_range", "read_toml", "set_parameter",
           "subspan_positions", "validate"]
