"""The observables of docs/model.md, computed (vectorised over samples) from recorded system coordinates.

Every consumer reads these through :class:`mmet_mb.results.Results`; nothing else re-derives them.
The raw inputs are the ODE2 coordinates q and velocities q̇ at each sample: a node's position is its
reference position plus q, a rigid node's rotation is exp(skew(reference rotation vector + q_rot)) and its
velocity coordinates are the body-frame angular velocity (Exudyn's Lie-group rotation-vector node).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .orbit import perifocal_to_eci
from .scene import Scene


def rotation_matrices(rotation_vectors: np.ndarray) -> np.ndarray:
    """exp(skew(v)) for (n, 3) rotation vectors → (n, 3, 3)."""
    return Rotation.from_rotvec(rotation_vectors).as_matrix()


_NEXT, _AFTER = [1, 2, 0], [2, 0, 1]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis, with broadcasting: the same products as ``np.cross`` (so the same bits),
    without its axis bookkeeping, which costs more than the arithmetic on a chunk's samples."""
    a, b = np.asarray(a), np.asarray(b)
    return a[..., _NEXT] * b[..., _AFTER] - a[..., _AFTER] * b[..., _NEXT]


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a·b of (n, 3) arrays → (n,)."""
    return np.einsum("ni,ni->n", a, b)


def plane_angle_and_rate(d, d_dot, P, Q, normal):
    """Angle from P towards Q of a line d projected on the plane ⊥ normal, and its rate (rad, rad/s).

    ``d``, ``d_dot``: (n, 3) or (3,); P, Q, normal: the plane's axes (3,). The inertial spin angle ψ_in of
    docs/model.md: the observables and the tracking reference both read it here.
    """
    d, d_dot = np.atleast_2d(d), np.atleast_2d(d_dot)
    # Row-wise einsum against the broadcast axes, not d @ normal: the same bits as the samples stored in
    # checkpoints written before this function existed, so resuming them stays bit-identical.
    P, Q, normal = (np.broadcast_to(axis, d.shape) for axis in (P, Q, normal))
    d_plane = d - dot(d, normal)[:, None] * normal
    d_plane_dot = d_dot - dot(d_dot, normal)[:, None] * normal
    angle = np.arctan2(dot(d_plane, Q), dot(d_plane, P))
    rate = dot(cross(d_plane, d_plane_dot), normal) / dot(d_plane, d_plane)
    return angle, rate


class States:
    """Node kinematics at n samples: positions, velocities, rotations, angular velocities."""

    def __init__(self, scene: Scene, t: np.ndarray, q: np.ndarray, q_t: np.ndarray):
        self.scene, self.t = scene, t
        self.position, self.velocity, self.rotation, self.omega_local = {}, {}, {}, {}
        self._memo = {}          # body and node kinematics derived once per States (they are asked for repeatedly)
        for node in scene.nodes:
            idx = node.ode2_index
            self.position[node.name] = node.reference[:3] + q[:, idx[:3]]
            self.velocity[node.name] = q_t[:, idx[:3]]
            if node.kind == "rigid":
                self.rotation[node.name] = rotation_matrices(node.reference[3:6] + q[:, idx[3:6]])
                self.omega_local[node.name] = q_t[:, idx[3:6]]
            else:
                self.rotation[node.name] = np.broadcast_to(np.eye(3), (len(t), 3, 3))
                self.omega_local[node.name] = np.zeros((len(t), 3))

    def velocity_matrix(self) -> np.ndarray:
        """All nodes' velocities and angular velocities side by side, (n, 6·nodes) (for finiteness checks)."""
        return np.concatenate([np.hstack([self.velocity[k], self.omega_local[k]]) for k in self.velocity], axis=1)

    def _memoised(self, key, compute):
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def omega_global(self, node_name: str) -> np.ndarray:
        return self._memoised(("omega", node_name), lambda: np.einsum("nij,nj->ni", self.rotation[node_name],
                                                                      self.omega_local[node_name]))

    def point(self, node_name: str, local) -> np.ndarray:
        """World position of a point fixed in a node's frame, (n, 3)."""
        return self.position[node_name] + self.rotation[node_name] @ np.asarray(local, float)

    def point_velocity(self, node_name: str, local) -> np.ndarray:
        arm = self.rotation[node_name] @ np.asarray(local, float)
        # np.cross, not cross(): its output's memory layout is what later row sums were evaluated on when
        # the checkpoints in tests/data were written, and a different layout changes their last bits.
        return self.velocity[node_name] + np.cross(self.omega_global(node_name), arm)

    def body_position(self, body_name: str) -> np.ndarray:
        b = self.scene.body(body_name)
        return self._memoised(("position", body_name), lambda: self.point(b.node_name, b.local_position))

    def body_velocity(self, body_name: str) -> np.ndarray:
        b = self.scene.body(body_name)
        return self._memoised(("velocity", body_name), lambda: self.point_velocity(b.node_name, b.local_position))

    def body_rotation(self, body_name: str) -> np.ndarray:
        b = self.scene.body(body_name)
        return self.rotation[b.node_name] @ b.local_rotation


def _angle_between(u, v, axis):
    """Signed angle from u to v about axis (all (n, 3))."""
    return np.arctan2(dot(np.cross(u, v), axis), dot(u, v))     # np.cross: see States.point_velocity


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def scalar_observables(states: States) -> dict[str, np.ndarray]:
    """The time series of docs/model.md that this scene has (angles wrapped; :func:`unwrap_angles` later)."""
    scene, p = states.scene, states.scene.params
    mu = p.orbit.mu
    out: dict[str, np.ndarray] = {}
    masses = np.array([n.mass_kg for n in scene.nodes])
    r_com = sum(m * states.position[n.name] for m, n in zip(masses, scene.nodes)) / masses.sum()
    v_com = sum(m * states.velocity[n.name] for m, n in zip(masses, scene.nodes)) / masses.sum()
    out["r_com"], out["v_com"] = r_com, v_com
    out["R"] = np.linalg.norm(r_com, axis=1)
    perifocal = perifocal_to_eci(p.orbit.inclination_rad, p.orbit.raan_rad, p.orbit.arg_perigee_rad)
    P, Q, normal = (np.broadcast_to(perifocal[:, k], r_com.shape) for k in range(3))
    out["theta"] = np.arctan2(np.einsum("ni,ni->n", r_com, Q), np.einsum("ni,ni->n", r_com, P))
    theta_dot = dot(cross(r_com, v_com), normal) / out["R"] ** 2
    out["theta_dot"] = theta_dot

    if scene.payloads:
        hub, payload = scene.hub, scene.payloads[0]
        d = states.body_position(payload) - states.body_position(hub)
        d_dot = states.body_velocity(payload) - states.body_velocity(hub)
        psi_inertial, psi_inertial_dot = plane_angle_and_rate(d, d_dot, perifocal[:, 0], perifocal[:, 1],
                                                              perifocal[:, 2])
        out["psi_inertial"] = psi_inertial
        out["psi_dot"] = psi_inertial_dot - theta_dot
        u = _unit(d)
        out["alpha"] = np.arcsin(np.clip(np.einsum("ni,ni->n", u, normal), -1.0, 1.0))
        body = scene.body(payload)
        if body.shape == "cylinder":
            z_ref = _unit(normal - np.einsum("ni,ni->n", normal, u)[:, None] * u)
            z_payload = states.body_rotation(payload)[:, :, 2]
            z_payload = z_payload - np.einsum("ni,ni->n", z_payload, u)[:, None] * u
            out["gamma"] = _angle_between(z_ref, _unit(z_payload), u)

    E_kin = np.zeros(len(states.t))
    E_grav = np.zeros(len(states.t))
    H = np.zeros((len(states.t), 3))
    for n in scene.nodes:
        v, w = states.velocity[n.name], states.omega_local[n.name]
        E_kin += 0.5 * n.mass_kg * np.einsum("ni,ni->n", v, v) + 0.5 * np.einsum("ni,ij,nj->n", w, n.inertia_local, w)
        points = states.position[n.name][:, None, :] + np.einsum("nij,kj->nki", states.rotation[n.name],
                                                                 n.gravity_points_local)
        E_grav -= mu * np.sum(n.gravity_masses_kg / np.linalg.norm(points, axis=2), axis=1)
        spin = np.einsum("nij,jk,nk->ni", states.rotation[n.name], n.inertia_local, w)
        H += n.mass_kg * cross(states.position[n.name], v) + spin
    out["E_kin"], out["E_grav"], out["H"] = E_kin, E_grav, H
    if scene.elastic_energy_terms:
        out["E_elastic"] = sum(term(states) for term in scene.elastic_energy_terms)
    if scene.motor is not None:
        out["P_motor"] = motor_power(states)
    for extra in scene.extra_observables:
        out.update(extra(states))
    return out


def motor_power(states: States) -> np.ndarray:
    """Power of the motor torque, W: τ·ω about the spin axis (relative to the stator in stator mode)."""
    motor = states.scene.motor
    if motor.reaction == "external":
        omega_rel = states.omega_local[motor.rotor][:, 2]
    else:
        axis = states.rotation[motor.stator][:, :, 2]
        omega_rel = np.einsum("ni,ni->n", states.omega_global(motor.rotor) - states.omega_global(motor.stator), axis)
    if motor.constant_torque_Nm is not None:
        torque = np.full_like(omega_rel, motor.constant_torque_Nm)
    else:
        torque = np.array([motor.torque(t, w) for t, w in zip(states.t, omega_rel)])
    return torque * omega_rel


def _points(states: States, fixed) -> np.ndarray:
    """World positions (n, k, 3) of k points fixed in node frames, ``fixed`` = [(node name, local), ...];
    one product per node rather than per point (a rigid model has one node carrying every body)."""
    out = np.empty((len(states.t), len(fixed), 3))
    by_node: dict[str, list[int]] = {}
    for k, (node_name, _) in enumerate(fixed):
        by_node.setdefault(node_name, []).append(k)
    for node_name, ks in by_node.items():
        local = np.array([fixed[k][1] for k in ks], float)
        # R @ local.T: the same products as per-point R @ local (checkpointed poses resume bit-identically)
        out[:, ks] = states.position[node_name][:, None, :] + np.swapaxes(states.rotation[node_name] @ local.T, 1, 2)
    return out


def pose_arrays(states: States) -> dict[str, np.ndarray]:
    """Body positions and quaternions (w, x, y, z), tether polyline points, for the viewer."""
    scene = states.scene
    n = len(states.t)
    positions = _points(states, [(b.node_name, b.local_position) for b in scene.bodies])
    quaternions = np.empty((n, len(scene.bodies), 4))
    by_frame: dict[tuple, list[int]] = {}     # bodies with the same node and the same local rotation
    for k, b in enumerate(scene.bodies):
        by_frame.setdefault((b.node_name, np.asarray(b.local_rotation, float).tobytes()), []).append(k)
    for ks in by_frame.values():
        rotation = states.body_rotation(scene.bodies[ks[0]].name)
        quaternions[:, ks] = Rotation.from_matrix(rotation).as_quat(scalar_first=True)[:, None, :]
    # One sign convention (w >= 0) so interpolating consumers do not see spurious flips.
    quaternions *= np.where(quaternions[..., :1] < 0.0, -1.0, 1.0)
    out = {"body_position": positions, "body_quaternion": quaternions}
    if scene.tether_points:
        out["tether_position"] = _points(states, [(tp.node_name, tp.local_position) for tp in scene.tether_points])
    return out


ANGLES = ("theta", "psi_inertial", "gamma", "e")   # unwrapped over the whole run
