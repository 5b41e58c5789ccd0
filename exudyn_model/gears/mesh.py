"""Gear-mesh connector along the line of action (paper Eq. 9, Fig. 11-1).

Kinematics (external spur pair, gear axes parallel to global z; law in
exudyn_model.gears.law)::

    delta = n . (u1 - u2) + s * (rb1 * phi1 + rb2 * phi2)
    n = s cos(alpha) t + sin(alpha) c,   t = e_z x c

``c``: unit centre line from the pinion (node 1) to the gear (node 2);
``phi_i``: spin angles about +z; ``u_i``: centre displacements; ``s = +1``
if the pinion drives turning positively about +z, else -1. ``n`` is the
direction of the force the pinion exerts on the gear (line of action tangent
to both base circles, Shigley's Mechanical Engineering Design, Sec. 13-5).
The mesh force ``F`` acts with ``+F n`` on the gear centre and ``-F n`` on the
pinion centre, with torques ``-s F rb1`` and ``-s F rb2`` about +z
(generalized forces -F d(delta)/dq), so the mesh loads the bearings. The
pinion roll angle ``th1 = s phi1`` sets the phase of k and e.

Exudyn realisation ('auxLOA'): two massless ``Node1D`` coordinates s1, s2 tied
by ``ObjectConnectorCoordinateVector`` constraints to the gear nodes
(``s1 = n.x1 + s rb1 phi1``, ``s2 = n.x2 - s rb2 phi2``; the constraint acts on
reference + displacement, exudyn notes pitfall 4, so the aux nodes get
matching reference values) and a scalar ``ObjectConnectorCoordinateSpringDamperExt``
between them with factors 1 (the factor-Jacobian bug, exudyn notes pitfall
1, does not apply). Method 'step' (default) sets its stiffness, offset (= e)
and velocityOffset (= de/dt) once per time step at the predicted end-of-step
pinion angle, the Newton iteration stays in C++; the contact law
(mesh_law module docstring) is a symbolic (C++) user function on top. Method
'python' evaluates the whole law in a Python user function in every Newton
iteration (reference, slow). Method 'symbolic' (an option; measured no faster) evaluates k, e, de/dt per step as
'step' does, but hands them to symbolic (C++) flank laws as three symbolic variables shared by
both flanks (exudyn_model.gears.symbolic_law) instead of six parameter writes, and the linear law
too is a symbolic function. The gear nodes must be ``NodeRigidBodyRxyz``
(spin = coordinate 5); the connector only needs those nodes, so it works for
gears on rigid, rotor and FFRF shafts.

Coast flank (contact law with backlash b > 0): a second auxLOA spring along
the mirrored line of action ``n_c = -s cos(alpha) t + sin(alpha) c`` (the
line tangent to the base circles on the other side), with approach
``delta_c = n_c . (u1 - u2) - s (rb1 phi1 + rb2 phi2)``, offset ``b - e`` and
velocityOffset ``-de/dt`` (same k); its force ``F_c >= 0`` acts with ``+F_c n_c``
on the gear. Both flank forces push the gear centres apart, and the backlash
shrinks by 2 sin(alpha) per unit of centre approach, as it does on real gears.
See docs/connectors.md for the measurements behind this choice and
docs/gear_mesh.md (section 9) for the contact law and the solver.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import exudyn as exu
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (MarkerNodeCoordinate, MarkerNodeCoordinates, Node1D,
                                  ObjectConnectorCoordinateSpringDamperExt, ObjectConnectorCoordinateVector,
                                  SensorNode, SensorObject, VObjectConnectorCoordinateSpringDamperExt)
import numpy as np

from exudyn_model.gears.law import (MeshGeometry, MeshLaw, _harmonics, _k_scalar, flank_force_scalar, mesh_error,
                                    mesh_error_rate, mesh_stiffness)
from exudyn_model.gears.step_update import MeshStepUpdate, MeshVariableUpdate, SplitMeshStepUpdate
from exudyn_model.gears.symbolic_law import MeshVariables, flank_expr, mesh_force_function
from exudyn_model.mbs.stepping import keep_alive, step_updater
from exudyn_model.physics.gear_pair import line_of_action

METHODS = ("step", "step-implicit", "python", "symbolic")


@dataclass
class GearMesh:
    """Handle of a mesh connector built by add_gear_mesh (not a parameter set).

    spring: CoordinateSpringDamperExt object of the drive flank
    (OutputVariableType.Force = F, .Displacement = delta, .Velocity =
    d delta/dt); aux_nodes, constraints: the auxLOA nodes and constraints; n:
    line-of-action vector. coast_spring, coast_aux_nodes, coast_constraints,
    n_coast: the same for the coast flank (None without backlash).
    """
    law: MeshLaw
    geometry: MeshGeometry
    pinion_node: int
    gear_node: int
    method: str
    n: np.ndarray
    spring: int
    aux_nodes: tuple
    constraints: tuple
    symbolic: object = None
    sensors: dict = field(default_factory=dict)
    user_function: object = None  # the installed springForceUserFunction (Python or symbolic), if any
    coast_spring: int | None = None
    coast_aux_nodes: tuple = ()
    coast_constraints: tuple = ()
    n_coast: np.ndarray | None = None
    coast_user_function: object = None
    static_function: object = None  # drive-flank function of the static preload (None: Exudyn's linear law)
    variables: object = None  # MeshVariables of method "symbolic" (k, e, de/dt of the current step)

    @property
    def has_coast_flank(self) -> bool:
        return self.coast_spring is not None


def _node_state(mbs, node):
    ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
    q0 = np.asarray(mbs.GetNodeParameter(node, "initialCoordinates"), float)
    v0 = np.asarray(mbs.GetNodeParameter(node, "initialVelocities"), float)
    return ref, q0, v0


def add_gear_mesh(mbs, pinion_node, gear_node, law: MeshLaw, geometry: MeshGeometry,
                  method="step", check_center_distance=True, center_tolerance=1e-3):
    """Add a line-of-action gear-mesh connector between two rigid gear bodies.

    pinion_node, gear_node: ``NodeRigidBodyRxyz`` nodes of the gear bodies
    (the pinion sets the mesh phase). method: 'step' (default; k, e, de/dt
    updated once per step at the predicted end-of-step pinion angle, Newton in
    C++; the contact law as a symbolic C++ user function) or 'python'
    (reference: Python user function reading the pinion state in every Newton
    iteration; slow). With ``law.contact_loss`` and ``law.backlash > 0`` a
    second spring carries the coast flank on the mirrored line of action
    (module docstring). The centre distance of the node reference positions
    must match (rb1 + rb2)/cos(alpha_w) within center_tolerance (relative).
    Returns a :class:`GearMesh` handle.
    """
    if method not in METHODS:
        raise ValueError(f"add_gear_mesh: method must be one of {METHODS}, got {method!r}")
    for nd in (pinion_node, gear_node):
        if str(mbs.GetNode(nd)["nodeType"]) != "RigidBodyRxyz":
            raise ValueError(f"add_gear_mesh: node {nd} must be a NodeRigidBodyRxyz "
                             "(the spin angle must be coordinate 5)")
    ref1, q01, v01 = _node_state(mbs, pinion_node)
    ref2, q02, v02 = _node_state(mbs, gear_node)
    cvec = ref2[:3] - ref1[:3]
    if abs(cvec[2]) > 1e-9 * max(1.0, np.linalg.norm(cvec)) or np.linalg.norm(cvec[:2]) <= 0:
        raise ValueError("add_gear_mesh: gear centres must be distinct and in a plane z = const")
    a = float(np.linalg.norm(cvec))
    rb1, rb2, s = geometry.base_radius_pinion, geometry.base_radius_gear, geometry.drive_sense
    a_geo = (rb1 + rb2) / math.cos(geometry.pressure_angle)
    if check_center_distance and abs(a - a_geo) > center_tolerance * a_geo:
        raise ValueError(f"add_gear_mesh: centre distance of the nodes {a:.6g} m does not match "
                         f"(rb1+rb2)/cos(pressure_angle) = {a_geo:.6g} m")
    n = line_of_action(cvec, geometry.pressure_angle, s)
    states = ((pinion_node, ref1, q01, v01), (gear_node, ref2, q02, v02))
    k_init, e_init, ed_init = _initial_coefficients(mbs, pinion_node, law, s)
    spring, aux, cons = _loa_spring(mbs, states, n, s * rb1, s * rb2, k_init, law.damping, e_init, ed_init)
    mesh = GearMesh(law=law, geometry=geometry, pinion_node=pinion_node, gear_node=gear_node,
                    method=method, n=n, spring=spring, aux_nodes=aux, constraints=cons)
    if law.contact_loss and law.backlash > 0:
        nc = line_of_action(cvec, geometry.pressure_angle, -s)
        mesh.coast_spring, mesh.coast_aux_nodes, mesh.coast_constraints = _loa_spring(
            mbs, states, nc, -s * rb1, -s * rb2, k_init, law.damping, law.backlash - e_init, -ed_init)
        mesh.n_coast = nc
    if method == "python":
        _install_python_law(mbs, mesh)
    elif method == "symbolic":
        _install_symbolic_law(mbs, mesh)
    else:
        if law.contact_loss:
            _install_symbolic_contact(mbs, mesh)
        if law.needs_update:
            cls = MeshStepUpdate if method == "step-implicit" else SplitMeshStepUpdate
            step_updater(mbs).add(cls(mbs, mesh))
    return mesh


def _loa_spring(mbs, states, n, r1, r2, k, c, offset, velocity_offset):
    """auxLOA spring along ``n``: approach n.(u1 - u2) + r1 phi1 + r2 phi2
    (signed radii r1, r2). Returns (spring, aux nodes, constraints)."""
    S1 = np.array([[n[0], n[1], n[2], 0.0, 0.0, r1]])
    S2 = np.array([[n[0], n[1], n[2], 0.0, 0.0, -r2]])
    aux, cons = [], []
    for (node, ref, q0, v0), S in zip(states, (S1, S2)):
        # constraint acts on reference + displacement (exudyn notes, pitfall 4)
        na = mbs.AddNode(Node1D(referenceCoordinates=[float(S[0] @ ref)],
                                initialCoordinates=[float(S[0] @ q0)],
                                initialVelocities=[float(S[0] @ v0)]))
        mg = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=node))
        ma = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=na))
        cons.append(mbs.AddObject(ObjectConnectorCoordinateVector(
            markerNumbers=[mg, ma], scalingMarker0=S.tolist(), scalingMarker1=[[1.0]])))
        aux.append(na)
    m1 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=aux[0], coordinate=0))
    m2 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=aux[1], coordinate=0))
    # Delta = q(m1) - q(m0) = (s1 - s1ref) - (s2 - s2ref) = approach
    spring = mbs.AddObject(ObjectConnectorCoordinateSpringDamperExt(
        markerNumbers=[m2, m1], stiffness=k, damping=c, offset=offset,
        velocityOffset=velocity_offset, visualization=VObjectConnectorCoordinateSpringDamperExt(show=False)))
    return spring, tuple(aux), tuple(cons)


def _symbolic_flank(mbs, spring, w):
    """The contact law (gears.symbolic_law.flank_expr) as a symbolic springForceUserFunction of
    ``spring`` with its stiffness, damping, offset, velocityOffset (set per step, _MeshStepUpdate)."""
    w = float(w)

    def uf(mbs, t, itemNumber, u, v, k, d, off, voff, fd, fs, ed, fv, fz):
        return flank_expr(k, d, w, u - off, v - voff)

    sym = CreateSymbolicUserFunction(mbs, uf, "springForceUserFunction", spring)
    mbs.SetObjectParameter(spring, "springForceUserFunction", sym)
    keep_alive(mbs, sym)
    return sym


def _install_symbolic_contact(mbs, mesh: GearMesh):
    """The contact law on the drive (and coast) flank as symbolic functions of the parameters."""
    w = mesh.law.contact_smoothing
    mesh.symbolic = mesh.user_function = _symbolic_flank(mbs, mesh.spring, w)
    if mesh.has_coast_flank:
        mesh.coast_user_function = _symbolic_flank(mbs, mesh.coast_spring, w)


def _install_symbolic_law(mbs, mesh: GearMesh):
    """Flank laws (and the linear law of the static preload) as symbolic functions of the mesh's
    per-step MeshVariables (gears.symbolic_law), set by a _MeshVariableUpdate."""
    law = mesh.law
    upd = MeshVariableUpdate(mbs, mesh)
    k_e = _initial_coefficients(mbs, mesh.pinion_node, law, mesh.geometry.drive_sense)
    mesh.variables = upd.variables = MeshVariables(f"mesh{int(mesh.spring)}", *k_e)
    if law.needs_update:
        step_updater(mbs).add(upd)

    def install(spring, flank):
        f = mesh_force_function(mbs, spring, law, mesh.variables, flank)
        keep_alive(mbs, f)
        mbs.SetObjectParameter(spring, "springForceUserFunction", f)
        return f

    if not law.contact_loss:
        mesh.user_function = install(mesh.spring, "linear")
        return
    mesh.static_function = install(mesh.spring, "linear")
    mesh.symbolic = mesh.user_function = install(mesh.spring, "drive")
    if mesh.has_coast_flank:
        mesh.coast_user_function = install(mesh.coast_spring, "coast")


def _initial_coefficients(mbs, pinion_node, law: MeshLaw, sense: int):
    """(k, e, de/dt) of `law` at the pinion's initial roll angle and speed (node parameters)."""
    ref, q0, v0 = _node_state(mbs, pinion_node)
    th0, w0 = sense * (ref[5] + q0[5]), sense * v0[5]
    return float(mesh_stiffness(law, th0)), float(mesh_error(law, th0)), float(mesh_error_rate(law, th0, w0))


def linear_for_static(mbs, mesh: GearMesh, linear: bool) -> None:
    """Switch a contact mesh to the linear law of its drive flank and the coast
    flank off (linear=True) or back to the contact law (False). A static solve
    from the unloaded start needs this: there the flanks are open, the contact
    law has no stiffness and the static problem is singular; at the loaded
    equilibrium (drive flank closed, coast flank open) both laws agree."""
    if not mesh.law.contact_loss or mesh.user_function is None:
        return
    static = 0 if mesh.static_function is None else mesh.static_function
    mbs.SetObjectParameter(mesh.spring, "springForceUserFunction", static if linear else mesh.user_function)
    if mesh.has_coast_flank:
        mbs.SetObjectParameter(mesh.coast_spring, "activeConnector", not linear)


def _install_python_law(mbs, mesh: GearMesh):
    """Reference: full law in a Python user function, pinion state read in
    every Newton iteration (current configuration)."""
    OV, node = exu.OutputVariableType, mesh.pinion_node
    law = mesh.law
    sense = mesh.geometry.drive_sense
    ref5 = float(np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"))[5])
    harm = _harmonics(law)
    k0, z, er, phi, c = law.k0, law.z_pinion, law.error_amplitude, law.error_phase, law.damping
    contact, bl, w = law.contact_loss, law.backlash, law.contact_smoothing

    def state():
        th = sense * (ref5 + mbs.GetNodeOutput(node, OV.Coordinates)[5])
        om = sense * mbs.GetNodeOutput(node, OV.Coordinates_t)[5]
        x = z * th
        return _k_scalar(k0, harm, x), er * math.sin(x + phi), er * z * om * math.cos(x + phi)

    def uf(mbs, t, itemNumber, u, v, *args):
        k, e, ed = state()
        if not contact:
            return k * (u - e) + c * (v - ed)
        return flank_force_scalar(k, c, w, u - e, v - ed)

    def uf_coast(mbs, t, itemNumber, u, v, *args):
        k, e, ed = state()
        return flank_force_scalar(k, c, w, u - (bl - e), v + ed)

    mbs.SetObjectParameter(mesh.spring, "springForceUserFunction", uf)
    keep_alive(mbs, uf)
    mesh.user_function = uf
    if mesh.has_coast_flank:
        mbs.SetObjectParameter(mesh.coast_spring, "springForceUserFunction", uf_coast)
        keep_alive(mbs, uf_coast)
        mesh.coast_user_function = uf_coast


def add_mesh_sensors(mbs, mesh: GearMesh, store=True):
    """Add sensors for the mesh force F [N] (OutputVariableType.Force; the
    drive flank's), the flank approach delta [m] along the line of action
    (Displacement; the dynamic transmission error including the centre
    motion), both gear nodes' coordinates (for the torsional transmission
    error s (rb1 th1 + rb2 th2)) and, with a coast flank, its force
    ("force_coast", >= 0) and approach ("deflection_coast", delta_c). Returns a dict of sensor numbers, also stored in
    mesh.sensors."""
    OV = exu.OutputVariableType
    s = {
        "force": mbs.AddSensor(SensorObject(objectNumber=mesh.spring, outputVariableType=OV.Force,
                                            storeInternal=store)),
        "deflection": mbs.AddSensor(SensorObject(objectNumber=mesh.spring,
                                                 outputVariableType=OV.Displacement,
                                                 storeInternal=store)),
        "pinion": mbs.AddSensor(SensorNode(nodeNumber=mesh.pinion_node,
                                           outputVariableType=OV.Coordinates, storeInternal=store)),
        "gear": mbs.AddSensor(SensorNode(nodeNumber=mesh.gear_node,
                                         outputVariableType=OV.Coordinates, storeInternal=store)),
    }
    if mesh.has_coast_flank:
        for key, ov in (("force_coast", OV.Force), ("deflection_coast", OV.Displacement)):
            s[key] = mbs.AddSensor(SensorObject(objectNumber=mesh.coast_spring, outputVariableType=ov,
                                                storeInternal=store))
    mesh.sensors.update(s)
    return s


def mesh_results(mbs, mesh: GearMesh):
    """Stored mesh signals (after add_mesh_sensors and a solve): dict with
    't' [s], 'force' F [N] (drive flank), 'deflection' delta [m] (flank
    approach along the line of action, incl. centre motion), 'torsional_te'
    s (rb1 phi1 + rb2 phi2) [m] (transmission error of the rotations alone,
    relative to the reference angles) and, with a coast flank,
    'force_coast' [N] (>= 0) and 'deflection_coast' delta_c [m]."""
    if not mesh.sensors:
        raise ValueError("mesh_results: call add_mesh_sensors before the simulation")
    F = np.asarray(mbs.GetSensorStoredData(mesh.sensors["force"]), float)
    d = np.asarray(mbs.GetSensorStoredData(mesh.sensors["deflection"]), float)
    p1 = np.asarray(mbs.GetSensorStoredData(mesh.sensors["pinion"]), float)
    p2 = np.asarray(mbs.GetSensorStoredData(mesh.sensors["gear"]), float)
    g = mesh.geometry
    te = g.drive_sense * (g.base_radius_pinion * p1[:, 6] + g.base_radius_gear * p2[:, 6])
    out = {"t": F[:, 0], "force": F[:, 1], "deflection": d[:, 1], "torsional_te": te}
    for key in ("force_coast", "deflection_coast"):
        if key in mesh.sensors:
            out[key] = np.asarray(mbs.GetSensorStoredData(mesh.sensors[key]), float)[:, 1]
    return out
