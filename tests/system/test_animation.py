"""The ParaView animation (exudyn_model.system.animation) against the run it shows.

References: the run's own recorded seat coordinates (a seat ring is rigid, RBE2: its nodes move
as u_j + theta_j x r), the recorded gear angles and bearing-force signals, Exudyn's own
positions of an FFRF body's mesh nodes and of a rigid body's points
(GetObjectOutputSuperElement / GetObjectOutputBody), and the 90-degree symmetry of the shaft
mesh (a quarter turn maps nodes onto nodes, so the pulled-back field can be compared with the
non-rotating field read at the rotated node). The files are read back with meshio, the .pvd
with an XML parser.
"""
from types import SimpleNamespace

import exudyn as exu
from exudyn.itemInterface import SensorNode
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix
import meshio
import numpy as np
import pytest
from scipy.spatial import cKDTree

from exudyn_model.config.params import load_train
from exudyn_model.config.parts import gear_params
from exudyn_model.gears.hub import add_gear
from exudyn_model.mbs.solve import SolverSettings, exudyn_settings
from exudyn_model.shafts.body import add_shaft
from exudyn_model.shafts.reduce import reduce_train_shaft
from exudyn_model.system.animation import AnimationSpec, add_animation_sensors, read_pvd, write_animation
from exudyn_model.system.animation_shapes import rotation_z, rotor_spin, seat_pose, shaft_frame, shaft_shape
from exudyn_model.system.build import build_train
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.simulate import run

T_END = 0.004
SPEC = AnimationSpec(window=(0.0, T_END), fps=2500, scale=1.0)


@pytest.fixture(scope="module")
def train():
    return load_train()


def _gear_node_sensors(model):
    """The test's own record of each gear node's Rxyz coordinates (the reference of the gear frames)."""
    OV = exu.OutputVariableType
    return {name: model.mbs.AddSensor(SensorNode(nodeNumber=gb.node, outputVariableType=OV.Coordinates,
                                                 storeInternal=True)) for name, gb in model.gears.items()}


@pytest.fixture(scope="module")
def animated(train, tmp_path_factory):
    model = build_train(train, ModelOptions(shafts="rotor"))
    add_animation_sensors(model)
    gear_sensors = _gear_node_sensors(model)
    res = run(model, SolverSettings(t_end=T_END), progress=False)
    model.gear_record = {g: np.array(model.mbs.GetSensorStoredData(sn)) for g, sn in gear_sensors.items()}
    pvd = write_animation(model, res, tmp_path_factory.mktemp("anim"), SPEC)
    return model, res, pvd


def _frames(pvd):
    frames = {}
    for d in read_pvd(pvd):
        frames.setdefault(d["timestep"], {})[d["name"]] = d["file"]
    return frames


def _origin(train, name):
    placement = next(s for s in train.shafts if s.name == name)
    return np.array([placement.center_xy[0], placement.center_xy[1], placement.z_offset])


def test_pvd_lists_every_frame_with_its_time_and_the_files_open_with_meshio(animated):
    model, res, pvd = animated
    frames = _frames(pvd)
    assert np.allclose(sorted(frames), np.arange(11) / 2500, rtol=0, atol=1e-9)  # 0, 0.4 ms, ..., 4 ms
    assert set(frames) <= set(res.t.tolist())  # each frame at a recorded sample
    parts = {f"shaft:{s.name}" for s in model.train.shafts} | {"gears", "bearings"}
    for t, files in frames.items():
        assert set(files) == parts, t
    last = frames[max(frames)]
    for name, f in last.items():
        m = meshio.read(f)
        assert len(m.points) > 0 and np.all(np.isfinite(m.points)), name
    shaft = meshio.read(last["shaft:input"])
    assert shaft.cells[0].type == "hexahedron20" and shaft.point_data["displacement"].shape == shaft.points.shape


@pytest.mark.parametrize("shaft", ["input", "output"])
def test_seat_ring_moves_by_the_recorded_seat_coordinates(animated, shaft):
    """At every frame, each seat ring's nodes are displaced by u_j + theta'_j x (x - c_j) (exactly, the
    ring is rigid) and sit where the recorded seat node's rotation Rxyz(theta_j) puts them (to the
    second order of the small angles)."""
    model, res, pvd = animated
    red = model.reductions[shaft]
    shape = shaft_shape(shaft, "rotor", red, _origin(model.train, shaft))
    q = res[f"shaft:{shaft}:q"]
    names = red.model.interface_names
    X = shape.nodes
    for t, files in _frames(pvd).items():
        i = int(np.argmin(np.abs(res.t - t)))
        m = meshio.read(files[f"shaft:{shaft}"])
        disp = m.point_data["displacement"]
        phi = rotor_spin(shape, q[i])
        ref = X @ rotation_z(phi).T + shape.origin
        assert np.allclose(m.points, ref + disp, rtol=0, atol=1e-12)
        for j, seat in enumerate(names):
            u, theta = q[i, 6 * j:6 * j + 3], q[i, 6 * j + 3:6 * j + 6]
            ring = shape.rings[seat]
            c = shape.origin + [0.0, 0.0, red.geometry.seat(seat).z_center]
            expected = u + np.cross(theta - [0.0, 0.0, phi], ref[ring] - c)
            scale = np.max(np.abs(disp[ring]))
            assert scale > 0
            assert np.max(np.abs(disp[ring] - expected)) <= 1e-9 * scale, (t, seat)
            # independent of phi: the ring turned by the seat node's own rotation (Exudyn's Rxyz), moved by u
            exact = c + u + (X[ring] - (c - shape.origin)) @ RotXYZ2RotationMatrix(theta).T
            small = theta - [0.0, 0.0, phi]
            second_order = 2 * (small @ small) * np.max(np.linalg.norm(X[ring] - (c - shape.origin), axis=1))
            assert np.max(np.abs(m.points[ring] - exact)) <= max(second_order, 1e-6 * scale), (t, seat)


def test_each_gear_turns_by_its_recorded_angle(animated):
    """Every frame: each gear's centre and angle in the file are those of the gear node's own record."""
    model, res, pvd = animated
    for t, files in _frames(pvd).items():
        m = meshio.read(files["gears"])
        gear_of_cell = m.cell_data["gear"][0]
        cells = m.cells[0].data
        for k, g in enumerate(model.train.gears):
            rec = model.gear_record[g.name]
            q = rec[int(np.argmin(np.abs(rec[:, 0] - t))), 1:]
            first = cells[np.flatnonzero(gear_of_cell == k)[0]]  # nodes 0, 4: inner radius, angle 0, both faces
            centre = model.shafts[g.shaft].seat_positions[g.seat] + q[:3]
            mid = 0.5 * (m.points[first[0]] + m.points[first[4]])  # mid-plane: the tilts act in second order
            assert abs(np.linalg.norm(mid - centre) - model.gears[g.name].params.hub_bore_radius) < 1e-9, g.name
            d = mid - centre
            angle = np.arctan2(d[1], d[0])
            assert abs(np.angle(np.exp(1j * (angle - q[5])))) < 1e-6, (t, g.name)
    assert min(abs(model.gear_record[g.name][-1, 6]) for g in model.train.gears) > 0.1  # they turned


def test_bearing_points_carry_the_recorded_forces(animated):
    model, res, pvd = animated
    for t, files in _frames(pvd).items():
        i = int(np.argmin(np.abs(res.t - t)))
        m = meshio.read(files["bearings"])
        F = m.point_data["force"]
        for k, b in enumerate(model.bearings):
            assert np.array_equal(F[k], [res[f"bearing:{b}:F{c}"][i] for c in "xyz"]), b
            seat = model.train.bearing(b).seat
            c = model.shafts[model.train.bearing(b).shaft].seat_positions[seat]
            assert np.linalg.norm(m.points[k] - c) < 1e-4  # at the seat (displaced by microns)


def test_the_default_run_records_nothing_more_and_the_same_signals(train, animated):
    model, res, _ = animated
    plain = run(build_train(train, ModelOptions(shafts="rotor")), SolverSettings(t_end=T_END), progress=False)
    extra = set(res.signals) - set(plain.signals)
    assert extra == {f"shaft:{s.name}:q" for s in train.shafts}
    for k, v in plain.signals.items():
        assert np.array_equal(v, res[k]), k
    assert np.array_equal(plain.t, res.t)


@pytest.mark.parametrize("shaft", ["input", "intermediate", "output"])
@pytest.mark.parametrize("turn", [0.5 * np.pi, np.pi, 2.5 * np.pi])
def test_a_quarter_turn_pulls_the_nonrotating_field_back_to_the_material_points(animated, shaft, turn):
    """v(X) = R(-phi) u(R(phi) X) at phi = a multiple of 90 deg, where R(phi) X is again a node of the
    mesh: exact for the seat part, within the Galerkin rotation generator's error for the eigenmodes
    (exp(2 pi J) = I to 1e-4; measured 5e-7 to 1.2e-5 of the field)."""
    model, _, _ = animated
    shape = shaft_shape(shaft, "rotor", model.reductions[shaft], np.zeros(3))
    X = shape.nodes
    dist, perm = cKDTree(X).query(X @ rotation_z(turn).T)  # node perm[i] sits where the turn takes node i
    assert np.max(dist) < 1e-9
    rng = np.random.default_rng(1)
    ns = shape.n_seats
    for part in ("seats", "modes"):
        q = np.zeros(shape.n_coordinates)
        if part == "seats":
            q[:6 * ns] = 1e-5 * rng.standard_normal(6 * ns)
        else:
            q[6 * ns:] = 1e-5 * rng.standard_normal(shape.n_coordinates - 6 * ns)
        q[5:6 * ns:6] -= rotor_spin(shape, q)  # a state without rigid spin: its field u is the non-rotating one
        assert abs(rotor_spin(shape, q)) < 1e-18
        u = (shape.field @ q).reshape(-1, 3)
        q_turned = q.copy()
        q_turned[5:6 * ns:6] += turn  # the same state, turned about the axis
        assert rotor_spin(shape, q_turned) == pytest.approx(turn, abs=1e-14)
        _, disp = shaft_frame(shape, q_turned)
        # disp at material node i = u at the spatial point R(turn) X_i, which is node perm[i]
        err = np.max(np.abs(disp - u[perm]))
        tol = 1e-11 if part == "seats" else 5e-5
        assert err <= tol * np.max(np.abs(u)), (part, err / np.max(np.abs(u)))


@pytest.mark.parametrize("kind", ["ffrf", "rigid"])
def test_ffrf_and_rigid_frames_put_the_nodes_where_exudyn_has_them(train, kind):
    """A free spinning input shaft with its gear (ideal hub) and initial modal velocities: the frame's node
    positions (from the animation sensors) equal Exudyn's own output for the body's mesh nodes / body
    points, and the seat pose that places the gear is the gear node's own (Rxyz) coordinates."""
    red = reduce_train_shaft(train, "input", with_ffrf=kind == "ffrf")
    origin = _origin(train, "input")
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = add_shaft(mbs, red, origin, kind=kind, omega=200.0)
    gear = next(g for g in train.gears if g.shaft == "input")
    gb = add_gear(mbs, body, gear.seat, gear_params(train, gear.name), 200.0, [0.0, 0.0, 0.0])
    if kind == "ffrf":
        n = red.model.n_modes
        mbs.SetNodeParameter(body.modal_node, "initialCoordinates_t", list(0.05 * np.sin(np.arange(n) + 1.0)))
    else:
        v = list(mbs.GetNodeParameter(body.frame_node, "initialVelocities"))
        mbs.SetNodeParameter(body.frame_node, "initialVelocities", [0.1, -0.2, 0.05] + v[3:])
    model = SimpleNamespace(mbs=mbs, shafts={"input": body}, reductions={"input": red}, gears={}, sensors={})
    add_animation_sensors(model)
    mbs.Assemble()
    mbs.SolveDynamic(exudyn_settings(SolverSettings(t_end=2e-4, step=1e-5, output_step=1e-5)))
    q = np.hstack([np.array(mbs.GetSensorStoredData(s))[-1, 1:] for s in model.sensors["shaft:input:q"]])
    shape = shaft_shape("input", kind, red, origin, body.mode_basis)
    ref, disp = shaft_frame(shape, q)
    OV = exu.OutputVariableType
    nodes = [0, 17, 1000, red.mesh.n_nodes - 1, *shape.rings[red.model.interface_names[-1]][:3]]
    for k in nodes:
        if kind == "ffrf":
            x = mbs.GetObjectOutputSuperElement(body.body, OV.Position, int(k))
        else:
            x = mbs.GetObjectOutputBody(body.body, OV.Position,
                                        localPosition=list(shape.nodes[k] - shape.center_of_mass))
        assert np.allclose(ref[k] + disp[k], x, rtol=0, atol=1e-12), k
    assert np.max(np.linalg.norm(disp, axis=1)) > 1e-7  # it moved and deformed
    pose = seat_pose(shape, q, gear.seat)
    exact = np.array(mbs.GetNodeOutput(gb.node, OV.Coordinates))
    assert np.allclose(pose[:3], exact[:3], rtol=0, atol=1e-10)
    assert np.allclose(pose[3:5], exact[3:5], rtol=0, atol=1e-9)
    assert abs(np.angle(np.exp(1j * (pose[5] - exact[5])))) < 1e-9
    assert np.max(np.abs(exact[:5])) > 1e-6  # the seat moved and tilted
