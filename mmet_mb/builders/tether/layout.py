"""What the tether is made of and how to read it: freedoms, mass layout, connector records, segment kinematics.

The bottom of the tether package: the assembly fills the records (one per Exudyn connector that the
observables and energy integrals recompute), and everything above reads the sampled states through the
kinematics here, with the same force law as the connectors' symbolic user functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...discretisation import lump_subspan
from ...parameters import Parameters, subspan_positions

X = np.array([1.0, 0.0, 0.0])
Z = np.array([0.0, 0.0, 1.0])
SUBSPANS = ((1, 1.0), (2, -1.0))   # (sub-span, sign of its direction along the tether x axis)


@dataclass(frozen=True)
class Freedoms:
    discrete: bool      # mass points along each sub-span
    torsion: bool       # twist about the tether axis
    pendular: bool      # free 3D motion of the tether (else straight along the arm)

    def __post_init__(self):
        if self.pendular and not self.torsion:
            raise ValueError("a pendular (flexible) tether has twist too: Freedoms(pendular=True) needs torsion=True")


@dataclass
class AttachPoint:
    node: str
    local: np.ndarray


@dataclass
class AxialSegment:
    """One axial spring-damper between two attach points; unstretched length fraction·L_cmd."""

    subspan: int
    index: int                 # 1 … N+1 from the rim
    start: AttachPoint
    end: AttachPoint
    fraction: float
    stiffness: float           # N/m: EA/ℓ_i with the nominal ℓ_i = f_i L0
    damping: float
    extension_m: float = 0.0   # rigid part between the attach point and the connector's end (payload: h_P/2)


@dataclass
class RotarySpring:
    """A RigidBodySpringDamper between two bodies: rotational stiffness/damping (x, y, z of frame 0) and
    an optional transverse (y, z) spring of body 1's marker point in frame 0 (the alignment spring)."""

    node0: str
    local0: np.ndarray
    node1: str
    local1: np.ndarray
    rotational_stiffness: np.ndarray    # (3,) N m/rad
    rotational_damping: np.ndarray      # (3,) N m s/rad
    transverse_stiffness: float = 0.0   # N/m on y, z of frame 0


@dataclass
class RootClamp:
    """½ k_root/ℓ1(t)² (y² + z²) of the first body's attach point in the rotor frame (two weighted RBSDs)."""

    subspan: int
    target: AttachPoint
    fraction: float            # ℓ1 = fraction·L_cmd
    extra_m: float             # distance added to ℓ1 (0: the target is on the segment's end)
    stiffness_Nm_rad: float


@dataclass
class Straightness:
    """Penalty ½ K_j |u_{j+1} − u_j|² at the interior points of the straight line of the axial models,
    and ½ k_align |u_root − e_x| at the hub for each sub-span (rotor attitude)."""

    nodes: list                 # chain node names, from payload 2 through the hub (index hub) to payload 1
    hub: int
    stiffness: np.ndarray       # (n,) K at each chain point (0 at the ends)
    align_stiffness: float

    @property
    def sides(self) -> tuple:
        """(index of the hub's neighbour, sign) of each sub-span the line still has (a cut one has none)."""
        return tuple((j, sign) for j, sign in ((self.hub + 1, 1.0), (self.hub - 1, -1.0)) if 0 <= j < len(self.nodes))


class TetherLayout:
    """The tether's mass layout and names for one set of parameters and freedoms, and its connector records."""

    def __init__(self, p: Parameters, freedoms: Freedoms, cuts: dict | None = None):
        self.params, self.freedoms = p, freedoms
        # Broken sub-spans {sub-span: segment index}: that segment is gone, the bodies outboard of it fly
        # free of the rotor (mmet_mb.release.breaks builds the scene after a break this way).
        self.cuts: dict[int, int] = dict(cuts or {})
        tp = p.tether
        self.L0 = tp.length_m
        self.EA = tp.youngs_modulus_Pa * tp.area_m2
        self.tension_only = tp.tension_only
        self.stator_mode = p.motor.reaction == "stator"
        if freedoms.discrete:
            lump = lump_subspan(tp.line_density_kg_m, self.L0, subspan_positions(p))
            self.seg_fractions = lump.segment_fractions
            self.point_masses = np.asarray(lump.point_masses_kg, float)
            self.rim_end_kg, self.payload_end_kg = lump.rim_end_mass_kg, lump.payload_end_mass_kg
        else:
            self.seg_fractions = np.array([1.0])
            self.point_masses = np.zeros(0)
            self.rim_end_kg = self.payload_end_kg = 0.0
        self.N = len(self.point_masses)
        # Filled by the assembly, read by the observables and energy integrals.
        self.segments: list[AxialSegment] = []
        self.rotary: list[RotarySpring] = []
        self.clamps: list[RootClamp] = []
        self.straightness: Straightness | None = None

    # -- names ------------------------------------------------------------------------------------------
    def point_name(self, subspan: int, i: int) -> str:
        """Mass point i (0-based) of a sub-span (1, 2): m1 … mN on sub-span 1, m{N+1} … m{2N} on 2."""
        return f"m{(subspan - 1) * self.N + i + 1}"

    def chain(self, subspan: int) -> list[str]:
        return [self.point_name(subspan, i) for i in range(self.N)] + [f"payload{subspan}"]

    def freed(self) -> set[str]:
        """The bodies outboard of a cut: no connector ties them to the rotor's side any more."""
        return {name for subspan, segment in self.cuts.items() for name in self.chain(subspan)[segment - 1:]}

    def attach_points(self, subspan: int) -> list[AttachPoint]:
        """Where the axial forces act on a sub-span: rim, mass points, payload centre.

        The tether meets the payload at its inner face; the last spring acts on the payload's centre
        with the half-length h_P/2 as a rigid extension (``AxialSegment.extension_m``), so the tension
        passes through the centre and puts no torque T·h_P/2·θ on the payload, whose tilt mode would
        otherwise stiffen with the spin (6 rad/s at Tn = 400) beyond the explicit step.
        """
        sign = 1.0 if subspan == 1 else -1.0
        rM = self.params.motor.radius_m
        pts = [AttachPoint("rotor", sign * rM * X)]
        pts += [AttachPoint(self.point_name(subspan, i), np.zeros(3)) for i in range(self.N)]
        pts.append(AttachPoint(f"payload{subspan}", np.zeros(3)))
        return pts

    # -- segment kinematics on sampled states -------------------------------------------------------------
    @staticmethod
    def segment_vectors(states, seg: AxialSegment):
        """The segment's vector (start → end) and its rate, (n, 3) each."""
        (p_end, v_end), (p_start, v_start) = _attach_kinematics(states, seg.end), _attach_kinematics(states, seg.start)
        return p_end - p_start, v_end - v_start

    def segment_length(self, states, seg: AxialSegment) -> np.ndarray:
        """Length of the tether segment (to the payload's face for the last one), m."""
        d, _ = self.segment_vectors(states, seg)
        return np.linalg.norm(d, axis=1) - seg.extension_m

    def axial_law(self, seg: AxialSegment, L, L_dot, L_cmd, rate):
        """Connector force (tension > 0), stretch dl, stretch rate w: the law of the symbolic user function."""
        dl = L - seg.fraction * L_cmd
        w = L_dot - seg.fraction * rate
        F = seg.stiffness * dl + seg.damping * w
        if self.tension_only:
            F = np.where(dl > 0.0, np.maximum(F, 0.0), 0.0)
        return F, dl, w

    def segment_force(self, states, seg: AxialSegment, L_cmd, rate) -> np.ndarray:
        d, v = self.segment_vectors(states, seg)
        L = np.linalg.norm(d, axis=1)
        F, _, _ = self.axial_law(seg, L - seg.extension_m, np.einsum("ni,ni->n", d, v) / L, L_cmd, rate)
        return F

    def segment_energy(self, seg: AxialSegment, L, L_cmd):
        """Elastic energy of one axial spring at length L under the command L_cmd, J."""
        dl = L - seg.fraction * L_cmd
        e = 0.5 * seg.stiffness * dl**2
        return np.where(dl > 0.0, e, 0.0) if self.tension_only else e

    @staticmethod
    def clamp_local(states, clamp: RootClamp) -> np.ndarray:
        """The clamp target's position in the rotor frame, (n, 3)."""
        d = states.point(clamp.target.node, clamp.target.local) - states.position["rotor"]
        return np.einsum("nji,nj->ni", states.rotation["rotor"], d)


def _attach_kinematics(states, point: AttachPoint):
    """Position and velocity of an attach point, (n, 3) each: a body centre (all but the rim) is the node
    itself, which spares the rotation of the per-step energy integrals (the same numbers: R·0 = 0)."""
    if not np.any(point.local):
        return states.position[point.node], states.velocity[point.node]
    return states.point(point.node, point.local), states.point_velocity(point.node, point.local)
