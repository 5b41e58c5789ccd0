"""The power-train system in Exudyn: shafts, gears, meshes, bearings, loads.

``build_train(train, options)`` puts the paper's system (section 5.1,
Fig. 11, 12) together from a TrainParams:

* each shaft as an FFRF (Craig-Bampton) or rigid body spinning at its
  steady speed (``options.shafts``), from the same cached reduced model;
* each gear as a rigid body (Rxyz node) fixed to its seat by an ideal hub;
* each gear pair as a line-of-action mesh (Eq. 9 along the LOA) with the
  potential-energy TVMS as a function of the pinion's actual angle and the
  mesh error of Eq. 5;
* each bearing as a bushing to the housing (Eq. 10) with the ball-bearing
  stiffness and damping at its mean load, ball-pass ripple, or an ideal
  support (``options.bearing_flexibility=False``, Fig. 16 b);
* the engine torque (Eq. 1, dynamic or its mean T0) on the input shaft's
  coupling seat, a speed governor that holds the engine speed, and the road
  load split on both ends of the output shaft.
The returned :class:`TrainModel` holds the Exudyn handles and sensors;
``exudyn_model.simulate`` runs it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np

from exudyn_model.params import TrainParams
from exudyn_model.operating_point import OperatingPoint, operating_point
from exudyn_model import train_physics as tp

SHAFT_KINDS = ("ffrf", "rigid", "rotor")
FLEXIBLE_KINDS = ("ffrf", "rotor")
ENGINE_MODES = ("dynamic", "average")
RIGID_SUPPORT_FACTOR = 100.0  # rigid shafts on "rigid" supports: k = 100 x the bearing stiffness


@dataclass(frozen=True)
class ModelOptions:
    """Switches of the system model (each excitation on/off, paper section 5.2).

    shafts: "rotor" (default: the Craig-Bampton shafts as linear rotors in the
    non-rotating frame, exudyn_model.rotor_body, docs/rotor_body.md) | "ffrf"
    (the same shafts as ObjectFFRFreducedOrder bodies, the reference the rotor is
    checked against; about 10x slower) | "rigid"; tvms: time-varying mesh stiffness (False: its
    mean); mesh_error: Eq. 5 on/off; bearing_flexibility: bushings (True) or
    ideal supports; bearing_ripple: ball-pass variation of the bearing
    stiffness; engine: "dynamic" (T(t), Eq. 1) or "average" (T0);
    contact_loss: F = 0 when teeth separate; stiffness_scale: factor on the
    FFRF shaft stiffness (1e4 ~ rigid); n_mesh_harmonics: Fourier terms of
    the TVMS (mesh harmonics above the time step's resolution are useless);
    n_engine_orders: half orders of the engine torque series; governor_time
    [s]: time constant of the speed governor (proportional gain J/tau);
    governor_integral_time [s]; shaft_damping [s]: stiffness-proportional
    modal damping of FFRF shafts; gravity: on/off (global -y); ffrf_frame:
    floating frame of FFRF shafts, "mean_axis" (default, docs/performance.md)
    or "interface" (the first seat). engine_model: "analytic" (Eq. 1 series of
    excitation.engine) or "multibody" (exudyn_model.engine_mbs); coupling (multibody
    only): "two-stage" (the engine run's flange torque as series) or "coupled" (the
    engine in this system behind a flexible coupling); crankshaft: "rigid" | "ffrf"
    of the multibody engine (exudyn_model.engine_coupling, docs/engine_mbs.md).
    bearing_tilt: the full Eq. 8 bearing matrices (tilting and cross terms,
    exudyn_model.bearing_bushing) instead of radial/axial stiffness only; off by
    default because the single-row angular-contact Eq. 8 has no tilt stiffness
    of its own but moves the support to the pressure centre, whose side
    depends on the mounting the train file does not give (docs/connectors.md).
    """

    shafts: str = "rotor"
    tvms: bool = True
    mesh_error: bool = True
    bearing_flexibility: bool = True
    bearing_ripple: bool = True
    engine: str = "dynamic"
    contact_loss: bool = False
    stiffness_scale: float = 1.0
    n_mesh_harmonics: int = 32
    n_engine_orders: int = 48
    governor_time: float = 0.05
    governor_integral_time: float = 0.2
    shaft_damping: float = 3e-6
    gravity: bool = False
    ffrf_frame: str = "mean_axis"
    engine_model: str = "analytic"
    coupling: str = "two-stage"
    crankshaft: str = "rigid"
    bearing_tilt: bool = False

    def __post_init__(self) -> None:
        from exudyn_model.engine_coupling import check_options

        check_options(self.engine_model, self.coupling, self.crankshaft, self.engine)
        if self.shafts not in SHAFT_KINDS:
            raise ValueError(f"shafts must be one of {SHAFT_KINDS}, got {self.shafts!r}")
        if self.engine not in ENGINE_MODES:
            raise ValueError(f"engine must be one of {ENGINE_MODES}, got {self.engine!r}")
        for k in ("stiffness_scale", "governor_time", "governor_integral_time"):
            if not getattr(self, k) > 0:
                raise ValueError(f"{k} must be > 0, got {getattr(self, k)!r}")
        for k in ("n_mesh_harmonics", "n_engine_orders"):
            v = getattr(self, k)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{k} must be an integer >= 1, got {v!r}")
        from exudyn_model.bodies import FFRF_FRAMES

        if self.ffrf_frame not in FFRF_FRAMES:
            raise ValueError(f"ffrf_frame must be one of {FFRF_FRAMES}, got {self.ffrf_frame!r}")
        if not isinstance(self.bearing_tilt, bool):
            raise ValueError(f"bearing_tilt must be True or False, got {self.bearing_tilt!r}")
        if not self.shaft_damping >= 0:
            raise ValueError(f"shaft_damping must be >= 0 s, got {self.shaft_damping!r}")


@dataclass
class TrainModel:
    """An assembled-ready Exudyn power train and its handles.

    sensors: name -> sensor number (stored internally), grouped by prefix:
    "mesh:<pair>:force", "gear:<gear>:position", "gear:<gear>:omega",
    "bearing:<name>" (support force via bearing_connector.support_force);
    records: per-step Python records (engine torque applied).
    """

    train: TrainParams
    options: ModelOptions
    op: OperatingPoint
    mbs: object
    system_container: object
    shafts: dict = field(default_factory=dict)
    gears: dict = field(default_factory=dict)
    meshes: dict = field(default_factory=dict)
    bearings: dict = field(default_factory=dict)
    sensors: dict = field(default_factory=dict)
    records: dict = field(default_factory=dict)
    engine_series: tuple = ()
    gear_ratio: float = 1.0
    input_gear: str = ""
    output_gear: str = ""


def gear_inertia(gear) -> tuple[float, float, float]:
    """(mass [kg], polar J [kg m^2], transverse J about the centre [kg m^2]) of
    a gear body modelled as an annulus from the hub bore to the reference
    radius over the face width (the teeth between root and tip carry about
    the same mass as a ring between root and reference radius)."""
    rho = gear.material.density
    ri, ro, b = gear.hub_bore_radius, gear.reference_radius, gear.face_width
    m = rho * math.pi * (ro**2 - ri**2) * b
    Jz = 0.5 * m * (ro**2 + ri**2)
    Jx = m * (3 * (ro**2 + ri**2) + b**2) / 12
    return m, Jz, Jx


def build_train(train: TrainParams, options: ModelOptions = ModelOptions(), progress=None,
                engine_series=None) -> TrainModel:
    """Build (not assemble) the Exudyn system of `train` (see module docstring).
    engine_series: a precomputed engine_coupling.EngineTorqueSeries for the
    two-stage multibody engine (None: run the engine here)."""
    import exudyn as exu
    from exudyn.itemInterface import LoadTorqueVector, MarkerBodyRigid, SensorBody, SensorNode
    from exudyn.utilities import RigidBodyInertia
    from exudyn_model.bodies import add_shaft
    from exudyn_model.connectors import (BearingLaw, MeshGeometry, MeshLaw, SpinReader, add_bearing,
                                         add_bearing_sensor, add_gear_hub, add_gear_mesh, add_mesh_sensors,
                                         step_updater)
    from exudyn_model.shafts import reduce_train_shaft
    from exudyn_model.train_loads import add_loads

    say = progress or (lambda msg: None)
    tp.check_train(train)
    op = operating_point(train)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    model = TrainModel(train, options, op, mbs, SC)
    OV = exu.OutputVariableType
    gravity = [0.0, -9.81, 0.0] if options.gravity else [0.0, 0.0, 0.0]

    # shafts
    for sp in train.shafts:
        # bearing tilts as boundary masters only matter for flexible shafts (rigid ones take mass and inertia);
        # the rotor needs every master of every seat as a coordinate (rotor_body.seat_coordinates)
        boundary = {}
        if options.shafts == "rotor":
            boundary = {"boundary": "full"}
        elif options.bearing_tilt and options.shafts == "ffrf" and train.fe.boundary == "loaded":
            boundary = {"boundary": "loaded-tilt"}
        # one cache entry serves both flexible kinds of a "full" basis (the FFRF arrays and the rotor's
        # gyroscopic matrix are cheap next to the reduction)
        flexible = options.shafts in FLEXIBLE_KINDS
        full = boundary.get("boundary", train.fe.boundary) == "full"
        red = reduce_train_shaft(train, sp.name, with_ffrf=flexible, with_rotor=flexible and full, progress=say,
                                 **boundary)
        origin = (sp.center_xy[0], sp.center_xy[1], sp.z_offset)
        model.shafts[sp.name] = add_shaft(mbs, red, origin, kind=options.shafts, omega=op.shaft_speeds[sp.name],
                                          stiffness_scale=options.stiffness_scale,
                                          stiffness_damping=options.shaft_damping, gravity=gravity,
                                          frame=options.ffrf_frame)
    # gears
    for g in train.gears:
        gp = tp.gear_params(train, g.name)
        m, Jz, Jx = gear_inertia(gp)
        pos = train.shaft(g.shaft).seat_position(g.seat)
        seat_node = model.shafts[g.shaft].seat_nodes.get(g.seat)
        if seat_node is not None:  # rotor shaft: the gear sits on its seat's Rxyz node (an ideal hub)
            body = _gear_on_node(mbs, seat_node, m, Jx, Jz, gravity)
            mg = model.shafts[g.shaft].seat_markers[g.seat]
        else:
            body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=m, inertiaTensor=np.diag([Jx, Jx, Jz])),
                                       referencePosition=list(pos),
                                       initialAngularVelocity=[0, 0, op.shaft_speeds[g.shaft]],
                                       nodeType=exu.NodeType.RotationRxyz, gravity=gravity, returnDict=True)
            mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0, 0, 0]))
            add_gear_hub(mbs, model.shafts[g.shaft].seat_markers[g.seat], mg)
        model.gears[g.name] = dict(body=body["bodyNumber"], node=body["nodeNumber"], marker=mg, params=gp, mass=m,
                                   polar_inertia=Jz)
        model.sensors[f"gear:{g.name}:position"] = mbs.AddSensor(SensorBody(
            bodyNumber=body["bodyNumber"], outputVariableType=OV.Displacement, storeInternal=True))
        model.sensors[f"gear:{g.name}:omega"] = mbs.AddSensor(SensorNode(
            nodeNumber=body["nodeNumber"], outputVariableType=OV.Coordinates_t, storeInternal=True))
    # gear meshes
    from exudyn_model.excitation.gear_stiffness import MeshStiffness
    from exudyn_model.excitation.mesh_error import pair_mesh_error, pair_mesh_damping
    ratio = 1.0
    for spec in train.gear_pairs:
        pair = tp.gear_pair(train, spec.name)
        ms = MeshStiffness(pair)
        k0, a, b = ms.fourier(options.n_mesh_harmonics)
        if not options.tvms:
            a, b = np.zeros(0), np.zeros(0)
        gp_, gg_ = model.gears[spec.pinion], model.gears[spec.gear]
        c = pair_mesh_damping(pair, k0, gp_["polar_inertia"], gg_["polar_inertia"])
        err = pair_mesh_error(pair).amplitude if options.mesh_error else 0.0
        law = MeshLaw(k0=k0, z_pinion=pair.pinion.n_teeth, cos_coeffs=tuple(a), sin_coeffs=tuple(b),
                      error_amplitude=err, damping=c, contact_loss=options.contact_loss)
        geo = MeshGeometry(pair.pinion.base_radius, pair.gear.base_radius, pair.working_pressure_angle,
                           drive_sense=op.pairs[spec.name].drive_sense)
        mesh = add_gear_mesh(mbs, gp_["node"], gg_["node"], law, geo)
        model.meshes[spec.name] = mesh
        for key, sn in add_mesh_sensors(mbs, mesh).items():
            model.sensors[f"mesh:{spec.name}:{key}"] = sn
        ratio *= pair.pinion.n_teeth / pair.gear.n_teeth
    model.gear_ratio = ratio
    # bearings
    from exudyn_model.excitation.bearing_dynamics import BearingDynamics
    from exudyn_model.connectors import ball_pass_order_outer
    for bm in train.bearings:
        body = model.shafts[bm.shaft]
        if not options.bearing_flexibility and options.shafts in FLEXIBLE_KINDS:
            law = BearingLaw(kxx=0.0, kyy=0.0, rigid=True, locating=tp.is_locating(train, bm.name))
        else:
            law = _bearing_law(train, bm.name, op, options, BearingDynamics, BearingLaw, ball_pass_order_outer)
            if not options.bearing_flexibility:
                # a rigid shaft on three ideal supports is statically indeterminate (redundant
                # constraints): stiff penalty springs give its equal-stiffness limit instead
                law = BearingLaw(kxx=RIGID_SUPPORT_FACTOR * law.kxx, kyy=RIGID_SUPPORT_FACTOR * law.kyy,
                                 cxx=law.cxx, cyy=law.cyy, locating=law.locating,
                                 kzz=RIGID_SUPPORT_FACTOR * law.kzz, czz=law.czz)
        seat = body.seat_markers[bm.seat] if law.has_matrix else body.seat_position_markers[bm.seat]
        brg = add_bearing(mbs, seat, law, spin_node=body.frame_node)
        add_bearing_sensor(mbs, brg)
        model.bearings[bm.name] = brg
    # engine torque + governor on the coupling seat of the input shaft, road load on the output shaft
    add_loads(model, mbs, LoadTorqueVector, SpinReader, step_updater, engine_series, say)
    _add_spin_lock(model, mbs)
    return model


def _gear_on_node(mbs, node, m, Jx, Jz, gravity):
    """A rigid gear body on an existing Rxyz node (centre of mass at the node)."""
    from exudyn.itemInterface import LoadMassProportional, MarkerBodyMass, ObjectRigidBody, VObjectRigidBody

    ob = mbs.AddObject(ObjectRigidBody(nodeNumber=node, physicsMass=m, physicsInertia=[Jx, Jx, Jz, 0.0, 0.0, 0.0],
                                       visualization=VObjectRigidBody(show=False)))
    if np.any(gravity):
        mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=ob)),
                                         loadVector=list(gravity)))
    return {"bodyNumber": ob, "nodeNumber": node}


def _add_spin_lock(model, mbs):
    """A constraint on the input gear's spin coordinate, active only for the
    static preload solve (the free rotation of the train makes the static
    problem singular otherwise); simulate.run switches it off afterwards."""
    from exudyn.itemInterface import MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate

    ng = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ng, coordinate=0))
    mi = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=model.gears[model.input_gear]["node"], coordinate=5))
    model.records["spin_lock"] = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mg, mi],
                                                                         activeConnector=True))


def _bearing_law(train, name, op, options, BearingDynamics, BearingLaw, bpo):
    """Bearing stiffness/damping at the mean load (tangent matrix of the exact
    load distribution, the recommendation of docs/ball_bearing.md), bearing
    y/z -> global x/y; ripple: mean relative harmonics of kyy and kzz at the
    outer-race ball-pass order."""
    b = tp.bearing_params(train, name)
    speed = abs(op.shaft_speeds[train.bearing(name).shaft])
    F = np.asarray(op.bearing_loads[name], float)
    if np.hypot(*F) < 1.0:
        F = np.array([1.0, 0.0])
    dyn = BearingDynamics(b, speed)
    rip = dyn.ripple(F, n_harmonics=2)
    kx, ky = rip.mean["kyy"], rip.mean["kzz"]
    cx, cy = rip.mean["cyy"], rip.mean["czz"]
    locating = tp.is_locating(train, name)
    kz = cz = 0.0
    if locating:
        Kq, Cq = dyn.eq8_matrices(F, ball_load="mean")
        kz, cz = float(Kq[0, 0]), float(Cq[0, 0])
    amps, phases = (), ()
    if options.bearing_ripple:
        rel = 0.5 * (np.asarray(rip.cos["kyy"]) / kx + np.asarray(rip.cos["kzz"]) / ky) \
            + 0.5j * (np.asarray(rip.sin["kyy"]) / kx + np.asarray(rip.sin["kzz"]) / ky)
        amps = tuple(float(v) for v in np.abs(rel))
        phases = tuple(float(v) for v in np.angle(rel))
    order = bpo(b.n_balls, b.ball_diameter, b.pitch_diameter, b.contact_angle) if any(amps) else 0.0
    ripple = dict(ripple_amplitudes=amps if any(amps) else (), ripple_phases=phases if any(amps) else (),
                  ball_pass_order=order)
    if options.bearing_tilt:  # the full Eq. 8 matrices (tilt and cross terms), docs/connectors.md
        from exudyn_model.bearing_bushing import train_bushing_matrices

        K, C = train_bushing_matrices(dyn, F, locating, kz, cz, pressure_centre=tp.pressure_centre(train, name))
        return BearingLaw(kxx=K[0, 0], kyy=K[1, 1], cxx=C[0, 0], cyy=C[1, 1], locating=locating, kzz=K[2, 2],
                          czz=C[2, 2], stiffness_matrix=K, damping_matrix=C, **ripple)
    return BearingLaw(kxx=kx, kyy=ky, cxx=cx, cyy=cy, locating=locating, kzz=kz, czz=cz, **ripple)
