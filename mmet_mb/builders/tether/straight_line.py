"""The straight-line penalty of the axial models: one ObjectGenericODE2 whose forces numpy computes.

In the *axial* models the tether line is kept straight through the hub by a penalty on the angles
between consecutive segments (½ K |u_{j+1} − u_j|², a three-point potential with exact gradients), whose
effective inertia is the segments' m ℓ², so K can be stiff at an explicit step; the rotor is aligned
with the line by the root stiffness.
"""

from __future__ import annotations

import math

import numpy as np

from ...scene import Scene
from .layout import Straightness


class StraightLineElement:
    """Force user function of an ObjectGenericODE2 over [rotor, chain nodes…] (positions; rotor rotation).

    V = Σ_j ½ K_j |u_j+ − u_j−|² over interior chain points (u: unit segment directions through the
    hub centre) + Σ_sub-spans ½ k_align |u_root − (±e_x)|² (rotor x axis e_x). Exact gradients; forces act
    at body centres (no torque), the alignment also torques the rotor. Momentum and energy conserving.
    """

    def __init__(self, scene: Scene, line: Straightness):
        self.line = line
        order = ["rotor"] + [n for n in line.nodes if n != "rotor"]
        offsets, index = {}, 0
        self.reference = []
        for name in order:
            node = scene.node(name)
            size = 6 if node.kind == "rigid" else 3
            offsets[name] = index
            ref = np.asarray(scene.mbs.GetNode(node.node)["referenceCoordinates"], float)
            self.reference.append(ref[:size])
            index += size
        self.n_coordinates = index
        self.reference = np.concatenate(self.reference)
        self.pos_index = np.array([[offsets[n] + j for j in range(3)] for n in line.nodes])
        self.pos_flat = self.pos_index.ravel()
        self.K_inner = line.stiffness[1:-1][:, None]
        self.hub = line.hub

    def __call__(self, mbs, t, itemNumber, q, q_t):
        # Kept to few numpy calls: at ~1 µs per call they, not the arithmetic, set the cost.
        q = np.asarray(q) + self.reference
        c = q[self.pos_index]                                   # (m, 3) chain positions
        seg = c[1:] - c[:-1]
        length = np.sqrt((seg * seg).sum(axis=1))
        u = seg / length[:, None]
        ua, ub = u[:-1], u[1:]
        dot = (ua * ub).sum(axis=1)[:, None]
        Fa = self.K_inner * (dot * ua - ub) / length[:-1, None]     # on the inner point j-1
        Fc = self.K_inner * (ua - dot * ub) / length[1:, None]      # on the outer point j+1
        forces = np.zeros_like(c)
        forces[:-2] = Fa
        forces[2:] += Fc
        forces[1:-1] -= Fa + Fc
        # rotor alignment with the root segments (hub → first point on each side), scalar arithmetic
        v0, v1, v2 = q[3], q[4], q[5]
        th2 = v0 * v0 + v1 * v1 + v2 * v2
        if th2 < 1e-24:
            sa, ca = 1.0, 0.5
        else:
            th = math.sqrt(th2)
            sa, ca = math.sin(th) / th, (1.0 - math.cos(th)) / th2
        A = ((1 - ca * (v1 * v1 + v2 * v2), -sa * v2 + ca * v0 * v1, sa * v1 + ca * v0 * v2),
             (sa * v2 + ca * v0 * v1, 1 - ca * (v0 * v0 + v2 * v2), -sa * v0 + ca * v1 * v2),
             (-sa * v1 + ca * v0 * v2, sa * v0 + ca * v1 * v2, 1 - ca * (v0 * v0 + v1 * v1)))
        ex, ey, ez = A[0][0], A[1][0], A[2][0]
        k_al = self.line.align_stiffness
        h = self.hub
        tx = ty = tz = 0.0
        for j_far, sgn in self.line.sides:
            wx, wy, wz = (u[h] if sgn > 0 else -u[h - 1])
            dx, dy, dz = sgn * ex, sgn * ey, sgn * ez
            wd = wx * dx + wy * dy + wz * dz
            g = k_al / (length[h] if sgn > 0 else length[h - 1])
            Fx, Fy, Fz = g * (dx - wd * wx), g * (dy - wd * wy), g * (dz - wd * wz)
            forces[j_far, 0] += Fx
            forces[j_far, 1] += Fy
            forces[j_far, 2] += Fz
            forces[h, 0] -= Fx
            forces[h, 1] -= Fy
            forces[h, 2] -= Fz
            tx += k_al * (dy * wz - dz * wy)
            ty += k_al * (dz * wx - dx * wz)
            tz += k_al * (dx * wy - dy * wx)
        out = np.zeros(self.n_coordinates)
        out[self.pos_flat] = forces.ravel()
        out[3] += A[0][0] * tx + A[1][0] * ty + A[2][0] * tz
        out[4] += A[0][1] * tx + A[1][1] * ty + A[2][1] * tz
        out[5] += A[0][2] * tx + A[1][2] * ty + A[2][2] * tz
        return out


def straightness_energy(states, line: Straightness) -> np.ndarray:
    c = np.stack([states.position[n] for n in line.nodes], axis=1)     # (n, m, 3)
    seg = np.diff(c, axis=1)
    u = seg / np.linalg.norm(seg, axis=2, keepdims=True)
    E = np.sum(line.stiffness[None, 1:-1] * (1.0 - np.einsum("nij,nij->ni", u[:, :-1], u[:, 1:])), axis=1)
    e = states.rotation["rotor"][:, :, 0]
    h = line.hub
    for _, sign in line.sides:       # u[h]: hub → sub-span 1's first point; u[h − 1]: sub-span 2's → hub
        E += line.align_stiffness * (1.0 - np.einsum("ni,ni->n", u[:, h] if sign > 0 else u[:, h - 1], e))
    return E
