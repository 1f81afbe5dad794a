"""Drag on bodies with an attitude and on the rigid tether, against hand computations; J2 and drag on the
MMET models with the energy audit."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial.transform import Rotation
import exudyn as exu

from mmet_mb import Parameters, build, simulate
from mmet_mb.builders.free_flight import FreeBody, free_flight
from mmet_mb.gravity import cylinder_inertia
from mmet_mb.energy import energy_audit
from mmet_mb.environment import VALLADO_TABLE_8_4
from mmet_mb.environment.install import install_environment
from mmet_mb.simulation import current_states


def table_density(h_m: float) -> float:
    """Vallado (2013) Table 8-4 by band look-up, written out here."""
    rows = [row for row in VALLADO_TABLE_8_4 if 1e3 * row[0] <= h_m]
    h0_km, rho0, scale_km = rows[-1]
    return rho0 * math.exp(-(h_m - 1e3 * h0_km) / (1e3 * scale_km))


def connector_forces(scene):
    """ECI force each drag connector applies to its body at the current state, N: the connector works in
    its marker 0's frame (on the body, possibly turned against it, docs/model.md §9), so its output force
    is turned by that marker's rotation."""
    mbs = scene.mbs
    forces = []
    for k in range(mbs.systemData.NumberOfObjects()):
        item = mbs.GetObject(k)
        if (item["objectType"] == "ConnectorRigidBodySpringDamper" and item["springForceTorqueUserFunction"]
                and int(item["markerNumbers"][1]) == int(scene._environment_ground_rigid_marker)):     # not the model's own
            marker = item["markerNumbers"][0]
            rotation = np.asarray(mbs.GetMarkerOutput(marker, exu.OutputVariableType.RotationMatrix), float)
            local = np.asarray(mbs.GetObjectOutput(k, exu.OutputVariableType.ForceLocal), float)
            forces.append(rotation.reshape(3, 3) @ local)
    return forces


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_cylinder_drag_follows_its_silhouette(seed):
    """A free cylinder at a random attitude: the connector's force equals −½ ρ C_D A |v_rel| v_rel with
    A = 2 r L sin φ + π r² |cos φ| (φ between axis and wind) and ρ from the table, to 1e-9 relative
    (round-off of the Tait–Bryan round trip)."""
    p = Parameters()
    p.environment.drag = True
    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=seed).as_matrix()
    r = np.array([6.9e6, 0.0, 0.0]) + rng.normal(0.0, 1e5, 3)
    v = np.array([0.0, 7.6e3, 0.0]) + rng.normal(0.0, 500.0, 3)
    radius, length, mass = 1.0, 2.0, 1000.0
    body = FreeBody("payload1", mass, "cylinder", r, v, rotation, np.zeros(3),
                    cylinder_inertia(mass, radius, length, [1.0, 0.0, 0.0]), None, radius, length,
                    np.array([1.0, 0.0, 0.0]))
    scene = free_flight(p, [body])
    install_environment(scene)
    scene.assemble()
    (force,) = connector_forces(scene)
    wind = v - np.cross([0.0, 0.0, p.environment.earth_rotation_rad_s], r)
    cos_phi = abs(rotation[:, 0] @ wind) / np.linalg.norm(wind)
    area = 2 * radius * length * math.sqrt(1 - cos_phi**2) + math.pi * radius**2 * cos_phi
    rho = table_density(np.linalg.norm(r) - p.orbit.earth_radius_m)
    expected = -0.5 * rho * p.environment.drag_coefficient * area * np.linalg.norm(wind) * wind
    np.testing.assert_allclose(force, expected, rtol=1e-9)


def test_rigid_tether_drag_against_the_line_integral():
    """rigid_mmet at t = 0 on an inclined orbit: the drag connectors' total force (bodies + tether halves)
    equals the bodies' drag plus the tether's cross-flow drag integrated along both sub-spans with scipy's
    quad (density and velocity varying continuously along the line), to 1 % (measured 8e-4): the pieces
    sample the tether at its 7 polyline points per sub-span, so the error is the discretisation's."""
    p = Parameters()
    p.environment.drag = True
    p.orbit.inclination_rad = 0.7
    p.initial.psi_rad = 0.6          # the tether neither along the wind nor across it
    scene = build("rigid_mmet", p)
    scene.assemble()
    total = sum(connector_forces(scene))
    states = current_states(scene, 0.0)
    node = scene.nodes[0].name
    R = states.rotation[node][0]
    omega = states.omega_global(node)[0]
    c = states.position[node][0]
    v_c = states.velocity[node][0]
    env, cd = p.environment, p.environment.drag_coefficient

    def wind_at(x):
        r = c + R @ x
        return r, v_c + np.cross(omega, R @ x) - np.cross([0.0, 0.0, env.earth_rotation_rad_s], r)

    expected = np.zeros(3)
    for b in scene.bodies:
        if b.shape != "cylinder":
            continue
        r, w = wind_at(b.local_position)
        axis = R @ b.axis_local
        cos_phi = abs(axis @ w) / np.linalg.norm(w)
        area = 2 * b.radius_m * b.length_m * math.sqrt(1 - cos_phi**2) + math.pi * b.radius_m**2 * cos_phi
        expected += -0.5 * table_density(np.linalg.norm(r) - p.orbit.earth_radius_m) * cd * area * np.linalg.norm(w) * w
    d = 2 * p.tether.outer_radius_m
    r_M, L0 = p.motor.radius_m, p.tether.length_m
    u = R[:, 0]
    for sign in (1.0, -1.0):
        def cross_flow(s, k):
            r, w = wind_at(sign * s * np.array([1.0, 0.0, 0.0]))
            w_n = w - (w @ u) * u
            return -0.5 * table_density(np.linalg.norm(r) - p.orbit.earth_radius_m) * cd * d * np.linalg.norm(w_n) * w_n[k]
        expected += [quad(cross_flow, r_M, r_M + L0, args=(k,), epsabs=0.0, epsrel=1e-10, limit=200)[0] for k in range(3)]
    print(f"drag on rigid_mmet at t = 0: pieces {total} N, line integral {expected} N")
    np.testing.assert_allclose(total, expected, rtol=0.01)


def test_flexible_chain_point_drag_in_a_turned_frame():
    """discrete_flexible at t = 0: the tether halves of m1 and m6, next to the rotor, are 1e-6 rad off their
    frames' axes, so their connectors work in a frame turned onto the half (pieces.aligned_frame); the other
    mass nodes' halves lie along an axis. Each mass node's force equals the
    cross-flow drag −½ ρ C_D d ℓ |v_n| v_n written out here in ECI (v_n the relative wind across the
    half's direction R u, ρ from the table), to 1e-9 relative (round-off of the turned frames)."""
    p = Parameters()
    p.environment.drag = True
    p.orbit.inclination_rad = 0.7
    scene = build("discrete_flexible", p)
    scene.assemble()
    states = current_states(scene, 0.0)
    env = p.environment
    forces = dict(zip([n.name for n in scene.nodes if any(pc.node_name == n.name for pc in scene.environment["drag_pieces"])],
                      connector_forces(scene)))          # one connector per node, in node order
    turned = []
    for piece in scene.environment["drag_pieces"]:
        if not piece.node_name.startswith("m"):
            continue
        (diameter, length, u_local), = piece.tether_halves
        if np.count_nonzero(u_local) > 1:
            turned.append(piece.node_name)
        R, r, v = (states.rotation[piece.node_name][0], states.position[piece.node_name][0],
                   states.velocity[piece.node_name][0])
        u = R @ u_local
        wind = v - np.cross([0.0, 0.0, env.earth_rotation_rad_s], r)
        normal = wind - (wind @ u) * u
        rho = table_density(np.linalg.norm(r) - p.orbit.earth_radius_m)
        expected = -0.5 * rho * env.drag_coefficient * diameter * length * np.linalg.norm(normal) * normal
        np.testing.assert_allclose(forces[piece.node_name], expected, rtol=1e-9)
    assert turned == ["m1", "m6"]


@pytest.mark.parametrize("model", ["rigid_mmet", "discrete_flexible", "discrete_axial"])
def test_mmet_audit_closes_with_j2_and_drag(model):
    """J2 and drag on every mass and piece, 0.3 orbits on an inclined orbit: the audit E_kin + E_grav +
    E_grav_J2 (+ E_elastic + E_dissipated) − W_motor − W_drag stays constant to 1e-9 of E_kin (the rigid
    audit without the environment closes to 1e-10 of E_kin, README), and the drag work it books is more
    than 100 times that drift (without W_drag the audit would not close)."""
    p = Parameters()
    p.environment.j2 = p.environment.drag = True
    p.orbit.inclination_rad = 0.7
    results = simulate(build(model, p), 0.3)
    audit = energy_audit(results)
    W_drag = float(results["W_drag"].values[-1])
    drift = np.abs(audit - audit[0]).max()
    print(f"{model}: W_drag {W_drag:.4e} J, audit drift {drift:.3e} J, drag_force_max "
          f"{results['drag_force_max'].values.max():.3e} N, E_grav_J2 {results['E_grav_J2'].values[0]:.4e} J")
    assert W_drag < 0.0
    assert drift <= 1e-9 * results["E_kin"].values[0]
    assert abs(W_drag) > 100 * drift


def test_cut_tether_points_are_dragged_in_free_flight():
    """After a cut the tether's mass points fly on alone (model free_flight): each is dragged as a tube of
    the tether's outer diameter d and the length ℓ = m/λ its mass stands for, orientation-averaged
    (A = (2π r² + 2π r ℓ)/4, a quarter of its surface): the Cartesian connector's force equals
    −½ ρ C_D A |v_rel| v_rel with ρ from the table, to 1e-12 relative."""
    p = Parameters()
    p.environment.drag = True
    r, v = np.array([6.95e6, 1e5, 2e5]), np.array([10.0, 7.5e3, 300.0])
    mass = 476.0
    scene = free_flight(p, [FreeBody("m3", mass, "point", r, v)])
    install_environment(scene)
    scene.assemble()
    mbs = scene.mbs
    (item,) = [k for k in range(mbs.systemData.NumberOfObjects())
               if mbs.GetObject(k)["objectType"] == "ConnectorCartesianSpringDamper"]
    force = -np.asarray(mbs.GetObjectOutput(item, exu.OutputVariableType.Force), float)
    radius, share = p.tether.outer_radius_m, mass / p.tether.line_density_kg_m
    area = (2 * math.pi * radius**2 + 2 * math.pi * radius * share) / 4
    wind = v - np.cross([0.0, 0.0, p.environment.earth_rotation_rad_s], r)
    rho = table_density(np.linalg.norm(r) - p.orbit.earth_radius_m)
    expected = -0.5 * rho * p.environment.drag_coefficient * area * np.linalg.norm(wind) * wind
    np.testing.assert_allclose(force, expected, rtol=1e-12)


def test_point_node_segment_halves_follow_the_chord():
    """discrete_axial's mass points are point nodes: their segment halves take the chord to the segment's
    other end (pieces.py). At t = 0 the tether is the same straight line as discrete_flexible's, whose
    halves use the node frames: the drag power of the two models agrees within 1e-5 (measured 3.7e-7, the
    chord running from the rotor's and payloads' centres instead of their tether points)."""
    from mmet_mb.simulation import initial_results
    power = {}
    for model in ("discrete_axial", "discrete_flexible"):
        p = Parameters()
        p.environment.drag = True
        p.orbit.inclination_rad = 0.7
        p.initial.psi_rad = 0.6
        scene = build(model, p)
        power[model] = float(initial_results(scene)["P_drag"].values[0])
        if model == "discrete_axial":
            assert scene.results_attrs["drag_chord_halves"] == 20       # 10 mass points, two halves each
    print(f"P_drag at t = 0: {power}")
    assert power["discrete_axial"] == pytest.approx(power["discrete_flexible"], rel=1e-5)
