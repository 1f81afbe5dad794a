"""The connectors of a flexible MMET: axial spring-dampers, root clamp, bending/twist, attitude holds, straight line.

*Root clamp and arm straightness without rotor-referenced penalties.* Any penalty that ties a payload
50 km away to the rotor's arm axis has the effective mass J_rotor/L² = 4e-6 kg, so no explicit penalty
can make that arm rigid. The root clamp is a transverse spring in the rotor frame on the first body,
k_root/ℓ1² (ℓ1 = f_1·L_cmd), realised by two RigidBodySpringDampers at the rim and at the nominal
first point whose weights (linear in the body's position along the arm) make the rotor's reaction act
exactly at the body: this is the exact gradient of ½ k_root/ℓ1² (y² + z²), so momentum and energy are
conserved (a single RigidBodySpringDamper 50 km from its marker would miss the lever moment; the
intrinsic formulation would put half of it on the far body). In the *axial* models the tether line is
kept straight through the hub by :mod:`.straight_line`, and the rotor is aligned with the line by the
same root stiffness. Axial forces, gravity and bending/twist are native Exudyn items.

In the flexible models every body after the rim is aligned with the segment arriving at it by a soft
transverse spring in its own frame at the previous point (alignment frequency ω_num); so relative
rotations between neighbours *are* the bending (E·I/ℓ) and twist (G·J/ℓ) of the tether, realised by
one RigidBodySpringDamper per segment. In the axial models every rigid body points at the hub (a
transverse spring of the hub's position in the body's frame at ω_num; unlike a Tait–Bryan tilt spring
it does not couple with the twist, which was measured to pump energy into the tilt), the twist free
with G·J/ℓ in the torsional models and held at ω_num in the others.

*Damping* (docs/model.md): c = 2ζ sqrt(k m_eff) with m_eff the reduced mass (axial) or reduced inertia
about the spring's axis (torsion, bending) of the two bodies joined. The numerical springs (alignment,
tilt hold, straightness, root clamp) are undamped: the root clamp's damper would damp only the rotor's
(numerical) wobble, its ζ on the pendular modes being ζ·sqrt(J'/I) ≈ 1e-5.

*Tension only* (``tether.tension_only``): the axial user function returns 0 when the segment is
shorter than its unstretched length and clips a net compressive spring+damper force to 0. The switch
is inside the user function, which is safe with the explicit solver (no Newton iteration).
"""

from __future__ import annotations

import math

import numpy as np
import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    MarkerBodyPosition, MarkerBodyRigid, MarkerNodePosition, MarkerNodeRigid, ObjectConnectorRigidBodySpringDamper,
    ObjectConnectorSpringDamper, ObjectGenericODE2, VObjectConnectorRigidBodySpringDamper,
    VObjectConnectorSpringDamper, VObjectGenericODE2,
)

from ...scene import Scene
from .bodies import TetherBodies
from .command import LengthCommand
from .layout import SUBSPANS, X, AxialSegment, RootClamp, RotarySpring, Straightness, TetherLayout
from .modes import NUMERICAL_MODE_RAD_S
from .straight_line import StraightLineElement

esym = exu.symbolic


def _reduced(a: float, b: float) -> float:
    """Reduced mass or inertia a·b/(a + b) (0 if either is 0)."""
    return a * b / (a + b) if a > 0 and b > 0 else 0.0


class Connectors:
    """Adds the tether's connectors to a scene whose bodies exist, recording each in the layout."""

    def __init__(self, scene: Scene, layout: TetherLayout, bodies: TetherBodies, command: LengthCommand):
        self.scene, self.layout, self.bodies, self.command = scene, layout, bodies, command
        self.markers: dict = {}
        self.keep: list = []                      # symbolic user functions and elements must stay alive
        self.numerical_modes: dict[str, float] = {}

    def _marker(self, node_name: str, local, rigid: bool) -> int:
        key = (node_name, tuple(np.round(np.asarray(local, float), 9)), rigid)
        if key not in self.markers:
            node = self.scene.node(node_name)
            mbs = self.scene.mbs
            if node.kind == "point" or (not rigid and not np.any(key[1])):   # centre: the node's position
                self.markers[key] = mbs.AddMarker(MarkerNodePosition(nodeNumber=node.node))
            elif not np.any(key[1]):                                          # centre: the node's frame
                self.markers[key] = mbs.AddMarker(MarkerNodeRigid(nodeNumber=node.node))
            elif rigid:
                self.markers[key] = mbs.AddMarker(MarkerBodyRigid(bodyNumber=node.body,
                                                                  localPosition=list(map(float, local))))
            else:
                self.markers[key] = mbs.AddMarker(MarkerBodyPosition(bodyNumber=node.body,
                                                                     localPosition=list(map(float, local))))
        return self.markers[key]

    def add_axial_springs(self) -> None:
        """Axial spring-dampers EA/ℓ_i, unstretched length f_i·L_cmd(t), optionally tension only: native
        Exudyn springs while the command is at its nominal length (the same law), on the symbolic user
        function from the first set-point that moves it, or from the start if tension only."""
        layout, mbs = self.layout, self.scene.mbs
        p = layout.params
        zeta = p.tether.damping_ratio
        tension_only = layout.tension_only
        L0 = layout.L0
        command = self.command

        def axial_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, force):
            fraction = force                           # the segment's fraction rides in 'force'
            dl = deltaL + fraction * (esym.Real(L0) - command.symbolic_length(t))
            f = stiffness * dl + damping * (deltaL_t - fraction * command.symbolic_rate)
            if tension_only:
                return esym.IfThenElse(dl > esym.Real(0.0), esym.max(f, esym.Real(0.0)), esym.Real(0.0))
            return f

        for subspan, _ in SUBSPANS:
            pts = layout.attach_points(subspan)
            for i in range(len(pts) - 1):
                if layout.cuts.get(subspan) == i + 1:      # the broken segment
                    continue
                a, b = pts[i], pts[i + 1]
                fraction = float(layout.seg_fractions[i])
                k_ax = layout.EA / (fraction * L0)
                m_a, m_b = self.scene.node(a.node).mass_kg, self.scene.node(b.node).mass_kg
                c_ax = 2.0 * zeta * math.sqrt(k_ax * m_a * m_b / (m_a + m_b))
                extension = 0.5 * p.payload.length_m if b.node.startswith("payload") else 0.0
                co = mbs.AddObject(ObjectConnectorSpringDamper(
                    markerNumbers=[self._marker(a.node, a.local, False), self._marker(b.node, b.local, False)],
                    referenceLength=fraction * L0 + extension, stiffness=k_ax, damping=c_ax,
                    visualization=VObjectConnectorSpringDamper(show=False)))
                uf = CreateSymbolicUserFunction(mbs, axial_force, "springForceUserFunction", co)
                self.keep.append(uf)
                switch = _symbolic_switch(mbs, co, uf, fraction)
                if tension_only:
                    switch()
                else:       # at the nominal command the native law k·ΔL + c·L̇ is the same law, ≈ 0.4 µs per step cheaper
                    command.when_moved(switch)
                layout.segments.append(AxialSegment(subspan, i + 1, a, b, fraction, k_ax, c_ax, extension))

    def _rigid_body_spring(self, spring: RotarySpring) -> None:
        K = np.diag([0.0, spring.transverse_stiffness, spring.transverse_stiffness, *spring.rotational_stiffness])
        D = np.diag([0.0, 0.0, 0.0, *spring.rotational_damping])
        self.scene.mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
            markerNumbers=[self._marker(spring.node0, spring.local0, True),
                           self._marker(spring.node1, spring.local1, True)],
            stiffness=K.tolist(), damping=D.tolist(), useIntrinsicFormulation=False,
            visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
        self.layout.rotary.append(spring)

    def add_root_clamps(self) -> None:
        """Root clamp k_root as the rotor-frame transverse spring k_root/ℓ1² on the first body (flexible)."""
        layout = self.layout
        k_root = layout.params.tether.root_stiffness_Nm_rad
        if k_root <= 0.0:
            return
        mbs, L0 = self.scene.mbs, layout.L0
        rM = layout.params.motor.radius_m
        for subspan, sign in SUBSPANS:
            if layout.cuts.get(subspan) == 1:              # broken at the root: nothing left to clamp
                continue
            target = layout.attach_points(subspan)[1]
            fraction = float(layout.seg_fractions[0])
            a_x, b_x = rM, rM + fraction * L0             # outward coordinates of the two rotor markers
            span = b_x - a_x
            extra = 0.5 * layout.params.payload.length_m if target.node.startswith("payload") else 0.0
            layout.clamps.append(RootClamp(subspan, target, fraction, extra, k_root))
            for at, weight_sign in ((a_x, -1.0), (b_x, 1.0)):
                co = mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
                    markerNumbers=[self._marker("rotor", sign * at * X, True),
                                   self._marker(target.node, target.local, True)],
                    useIntrinsicFormulation=False, visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
                force = _clamp_force_function(self.command, k_root, fraction, extra, weight_sign * sign / span)
                uf = CreateSymbolicUserFunction(mbs, force, "springForceTorqueUserFunction", co)
                mbs.SetObjectParameter(co, "springForceTorqueUserFunction", uf)
                self.keep.append(uf)

    def add_segment_frames(self) -> None:
        """Flexible models: each body aligned with its arriving segment; bending E·I/ℓ and twist G·J/ℓ between
        neighbours (root: twist only, the clamp does the bending), one RigidBodySpringDamper per segment."""
        layout = self.layout
        tp = layout.params.tether
        zeta = tp.damping_ratio
        GJ = tp.shear_modulus_Pa * tp.polar_moment_m4
        EI = tp.youngs_modulus_Pa * tp.area_moment_m4
        hP = layout.params.payload.length_m
        for subspan, sign in SUBSPANS:
            pts = layout.attach_points(subspan)
            names = ["rotor"] + layout.chain(subspan)
            for i in range(1, len(names)):
                if layout.cuts.get(subspan) == i:           # the broken segment joined names[i - 1] and names[i]
                    continue
                ell = float(layout.seg_fractions[i - 1] * layout.L0)
                body, prev = names[i], names[i - 1]
                node_b, node_p = self.scene.node(body), self.scene.node(prev)
                # marker 0: body's frame at the previous attach point's nominal place
                d = ell + (0.5 * hP if body.startswith("payload") else 0.0)
                J_b = node_b.inertia_local
                k_align = J_b[1, 1] * NUMERICAL_MODE_RAD_S**2 / d**2
                k_tw = GJ / ell
                k_b = 0.0 if prev == "rotor" else EI / ell
                J_p = node_p.inertia_local if prev != "rotor" else self.bodies.rotor_physical_J
                c_tw = 2 * zeta * math.sqrt(k_tw * _reduced(J_b[0, 0], J_p[0, 0]))
                c_b = 2 * zeta * math.sqrt(k_b * _reduced(J_b[1, 1], J_p[1, 1])) if k_b else 0.0
                self._rigid_body_spring(RotarySpring(body, -sign * d * X, prev, pts[i - 1].local,
                                                     np.array([k_tw, k_b, k_b]), np.array([c_tw, c_b, c_b]),
                                                     k_align))

    def add_attitude_holds(self) -> None:
        """Axial models: every rigid body points at the hub (a transverse spring of the hub's position in
        the body's frame, J_t·ω_num²/x², invariant under twist, so it does not couple with the twist as a
        Tait–Bryan tilt spring would); twist G·J/ℓ between neighbours (torsional models) or held to the
        rotor at ω_num (the others). Numerical springs are undamped."""
        layout = self.layout
        tp = layout.params.tether
        zeta = tp.damping_ratio
        GJ = tp.shear_modulus_Pa * tp.polar_moment_m4
        w2 = NUMERICAL_MODE_RAD_S**2
        x = self.bodies.stretch["positions"]
        hP = layout.params.payload.length_m
        freed = layout.freed()
        for subspan, sign in SUBSPANS:
            prev = "rotor"
            for i, body in enumerate(layout.chain(subspan)):
                node = self.scene.node(body)
                if node.kind != "rigid":
                    continue
                held = body not in freed      # past a break: no hold to the hub, twist only within the freed piece
                if layout.freedoms.torsion and (held or prev in freed):
                    k_tw = GJ / (float(layout.seg_fractions[i]) * layout.L0)
                    J_p = self.scene.node(prev).inertia_local if prev != "rotor" else self.bodies.rotor_physical_J
                    c_tw = 2 * zeta * math.sqrt(k_tw * _reduced(node.inertia_local[0, 0], J_p[0, 0]))
                    self._rigid_body_spring(RotarySpring(body, np.zeros(3), prev, np.zeros(3),
                                                         np.array([k_tw, 0.0, 0.0]), np.array([c_tw, 0.0, 0.0])))
                if held:
                    J_b = node.inertia_local
                    to_hub = x[i] + (0.5 * hP if body.startswith("payload") else 0.0)
                    hold = RotarySpring(body, -sign * to_hub * X, "rotor", np.zeros(3), np.zeros(3), np.zeros(3),
                                        J_b[1, 1] * w2 / to_hub**2)
                    if not layout.freedoms.torsion:
                        hold.rotational_stiffness = np.array([J_b[0, 0] * w2, 0.0, 0.0])
                    self._rigid_body_spring(hold)
                prev = body

    def add_straight_line(self) -> None:
        """Axial models: the tether line stays straight through the hub (three-point penalty, exact gradient)."""
        layout = self.layout
        chain2 = layout.chain(2)[::-1]
        nodes = chain2 + ["rotor"] + layout.chain(1)
        hub = len(chain2)
        x = self.bodies.stretch["positions"]
        hP = layout.params.payload.length_m
        centres = np.append(x[:-1], x[-1] + 0.5 * hP)                 # chain body centres from the hub
        coord = np.concatenate([-centres[::-1], [0.0], centres])
        kept = [j for j, name in enumerate(nodes) if name not in layout.freed()]   # a freed piece leaves the line
        if len(kept) < 2:
            return
        nodes, coord, hub = [nodes[j] for j in kept], coord[kept], kept.index(hub)
        masses = np.array([self.scene.node(n).mass_kg for n in nodes])
        K = np.zeros(len(nodes))
        G = np.zeros((len(nodes), len(nodes)))
        for j in range(1, len(nodes) - 1):
            l_in, l_out = coord[j] - coord[j - 1], coord[j + 1] - coord[j]
            # each of the three points alone (the others held) at most at ω_num
            K[j] = NUMERICAL_MODE_RAD_S**2 * min(masses[j] / (1.0 / l_in + 1.0 / l_out) ** 2,
                                                 masses[j - 1] * l_in**2, masses[j + 1] * l_out**2)
            g = np.zeros(len(nodes))
            g[j - 1:j + 2] = 1.0 / l_in, -(1.0 / l_in + 1.0 / l_out), 1.0 / l_out
            G += K[j] * np.outer(g, g)
        s_m = 1.0 / np.sqrt(masses)
        w2_max = np.linalg.eigvalsh(s_m[:, None] * G * s_m[None, :]).max()
        self.numerical_modes["straightness"] = float(np.sqrt(max(w2_max, 0.0)))
        layout.straightness = Straightness(nodes, hub, K, layout.params.tether.root_stiffness_Nm_rad)
        element = StraightLineElement(self.scene, layout.straightness)
        node_numbers = [self.scene.node(n).node for n in ["rotor"] + [n for n in nodes if n != "rotor"]]
        n = element.n_coordinates
        self.scene.mbs.AddObject(ObjectGenericODE2(nodeNumbers=node_numbers, massMatrix=np.zeros((n, n)),
                                                   forceUserFunction=element,
                                                   visualization=VObjectGenericODE2(show=False)))
        self.keep.append(element)


def _symbolic_switch(mbs, item: int, user_function, fraction: float):
    """Puts an axial spring on its symbolic user function (the segment's fraction rides in 'force',
    which the native law would add as a force, so it is set only here)."""
    def switch() -> None:
        mbs.SetObjectParameter(item, "force", fraction)
        mbs.SetObjectParameter(item, "springForceUserFunction", user_function)
    return switch


def _clamp_force_function(command: LengthCommand, k_root: float, fraction: float, extra: float,
                          weight_slope: float):
    """One of the two weighted root-clamp RigidBodySpringDampers: force k_root/ℓ1(t)²·w·(0, u_y, u_z) with
    w = 1 + weight_slope·u_x, linear in the body's position along the arm, so that the two weights sum
    to 1 and place the rotor's reaction exactly at the body (see the module docstring)."""
    def clamp_force(mbs, t, itemNumber, displacement, rotation, velocity, angularVelocity, stiffness, damping,
                    rotJ0, rotJ1, offset):
        ell = esym.Real(fraction) * command.symbolic_length(t) + esym.Real(extra)
        k_t = esym.Real(k_root) / (ell * ell)
        w = esym.Real(1.0) + esym.Real(weight_slope) * displacement[0]
        zero = esym.Real(0.0)
        return [zero, k_t * w * displacement[1], k_t * w * displacement[2], zero, zero, zero]
    return clamp_force
