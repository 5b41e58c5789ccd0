"""The power-train system in Exudyn: shafts, gears, meshes, bearings, loads.

``build_train(train, options)`` puts the paper's system (section 5.1,
Fig. 11, 12) together from a TrainParams:

* each shaft as a stationary-frame rotor (default), FFRF or rigid body spinning at its
  steady speed (``options.shafts``), from the same cached reduced model (exudyn_model.shafts);
* each gear as a rigid body (Rxyz node) on its seat (exudyn_model.gears.hub);
* each gear pair as a line-of-action mesh (Eq. 9 along the LOA) with the
  potential-energy TVMS as a function of the pinion's actual angle and the
  mesh error of Eq. 5;
* each bearing as a bushing to the housing (Eq. 10) with the ball-bearing
  stiffness and damping at its mean load, ball-pass ripple, or an ideal
  support (``options.bearing_flexibility=False``, Fig. 16 b);
* the engine drive on the input shaft's coupling seat: the engine's rotating inertia
  (crankshaft, flywheel, crank train) in front of the flexible [coupling], driven by the
  engine torque or the multibody engine (exudyn_model.engine.drive), and the
  road load split on both ends of the output shaft (exudyn_model.system.loads).
The returned :class:`TrainModel` holds the Exudyn handles and sensors;
``exudyn_model.system.simulate`` runs it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import exudyn as exu
from exudyn.itemInterface import MarkerNodeCoordinate, NodePointGround, ObjectConnectorCoordinate, SensorNode
import numpy as np

from exudyn_model.bearings.base import add_bearing_sensor, symbolic_ripple
from exudyn_model.bearings.connector import add_bearing, bearing_model
from exudyn_model.bearings.law import BearingLaw
from exudyn_model.bearings.train_law import train_bearing_law
from exudyn_model.config import parts as tp
from exudyn_model.config.operating_point import OperatingPoint, operating_point
from exudyn_model.config.params import TrainParams
from exudyn_model.gears.hub import add_gear
from exudyn_model.gears.law import MeshGeometry, MeshLaw
from exudyn_model.gears.mesh import add_gear_mesh, add_mesh_sensors
from exudyn_model.physics.gear_stiffness import MeshStiffness
from exudyn_model.physics.mesh_error import pair_mesh_damping, pair_mesh_error
from exudyn_model.shafts.body import add_shaft
from exudyn_model.shafts.reduce import reduce_train_shaft
from exudyn_model.system.loads import add_loads
from exudyn_model.system.options import FLEXIBLE_KINDS, RIGID_SUPPORT_FACTOR, ModelOptions


@dataclass
class TrainModel:
    """An assembled-ready Exudyn power train and its handles.

    shafts: name -> ShaftBody; gears: name -> GearBody; meshes: pair -> GearMesh;
    bearings: name -> Bearing; sensors: name -> sensor number (stored internally),
    grouped by prefix: "mesh:<pair>:force", "gear:<gear>:position", "gear:<gear>:omega";
    engine: the engine drive's handle (exudyn_model.engine.drive); spin_lock: the
    constraint object that holds the input spin during the static preload.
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
    engine: object = None
    spin_lock: object = None
    engine_series: tuple = ()
    gear_ratio: float = 1.0
    input_gear: str = ""
    output_gear: str = ""
    reductions: dict = field(default_factory=dict)  # shaft name -> its fem.pipeline.ReducedShaft (system.animation)


# the mesh error of Eq. 5 from the tolerance that measures transmission error: the tooth-to-tooth
# single-flank composite tolerance f_i' (ISO 1328-1:1995 = GB/T 10095.1), e_r = combined f_i' / 2 along
# the line of action (physics.mesh_error; docs/gear_accuracy.md)
MESH_ERROR_TOLERANCE = {"tolerance": "f_i'", "edition": "1995", "combination": "rss"}
# how the mesh and bearing-ripple laws run in the step: "step" = the per-step Python values written into
# the connectors' parameters (the fastest, measured), "symbolic" = the same values as symbolic variables of
# symbolic (C++) connector laws (gears.symbolic_law, bearings.base.SymbolicRipple), "python" (meshes only) =
# the per-Newton-iteration Python reference (docs/performance.md, "rotor hot path")
LAW_METHOD = "step"


def mesh_method(options) -> str:
    """The gear-mesh connector's method for these options: LAW_METHOD, except that the split mesh stiffness
    ("step", gears.step_update.SplitMeshStepUpdate) gives way to the implicit one ("step-implicit") with FFRF
    shafts: there it saves no Newton iteration (the rotating frame's Jacobian ageing dominates, 3.76 per step
    either way) and moves pair 2 by 0.2 % of its RMS force (docs/performance.md)."""
    return "step-implicit" if LAW_METHOD == "step" and options.shafts == "ffrf" else LAW_METHOD
# rotor shafts: fold the gears into the shafts' constant matrices (gears.hub.fold_gear_into_rotor)
FOLD_GEARS = True


def build_train(train: TrainParams, options: ModelOptions = ModelOptions(), progress=None,
                engine_series=None) -> TrainModel:
    """Build (not assemble) the Exudyn system of `train` (see module docstring).
    engine_series: a precomputed engine_coupling.EngineTorqueSeries for the
    two-stage multibody engine (None: run the engine here)."""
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
        model.reductions[sp.name] = red
        origin = (sp.center_xy[0], sp.center_xy[1], sp.z_offset)
        model.shafts[sp.name] = add_shaft(mbs, red, origin, kind=options.shafts, omega=op.shaft_speeds[sp.name],
                                          stiffness_scale=options.stiffness_scale,
                                          stiffness_damping=options.shaft_damping, gravity=gravity,
                                          frame=options.ffrf_frame)
    # gears
    for g in train.gears:
        gb = add_gear(mbs, model.shafts[g.shaft], g.seat, tp.gear_params(train, g.name), op.shaft_speeds[g.shaft],
                      gravity, fold=FOLD_GEARS and options.fold_gears)
        model.gears[g.name] = gb
        model.sensors[f"gear:{g.name}:position"] = mbs.AddSensor(SensorNode(  # the gear centre is its node
            nodeNumber=gb.node, outputVariableType=OV.Displacement, storeInternal=True))
        model.sensors[f"gear:{g.name}:omega"] = mbs.AddSensor(SensorNode(
            nodeNumber=gb.node, outputVariableType=OV.Coordinates_t, storeInternal=True))
    # gear meshes
    ratio = 1.0
    for spec in train.gear_pairs:
        pair = tp.gear_pair(train, spec.name)
        ms = MeshStiffness(pair)
        k0, a, b = ms.fourier(options.n_mesh_harmonics)
        if not options.tvms:
            a, b = np.zeros(0), np.zeros(0)
        gp_, gg_ = model.gears[spec.pinion], model.gears[spec.gear]
        c = pair_mesh_damping(pair, k0, gp_.polar_inertia, gg_.polar_inertia)
        err = options.mesh_error_scale * pair_mesh_error(pair, **MESH_ERROR_TOLERANCE).amplitude \
            if options.mesh_error else 0.0
        contact = options.mesh_law == "contact"
        law = MeshLaw(k0=k0, z_pinion=pair.pinion.n_teeth, cos_coeffs=tuple(a), sin_coeffs=tuple(b),
                      error_amplitude=err, damping=c, contact_loss=contact,
                      backlash=pair_backlash(train, spec.name, options) if contact else 0.0,
                      contact_smoothing=options.contact_smoothing)
        geo = MeshGeometry(pair.pinion.base_radius, pair.gear.base_radius, pair.working_pressure_angle,
                           drive_sense=op.pairs[spec.name].drive_sense)
        mesh = add_gear_mesh(mbs, gp_.node, gg_.node, law, geo, method=mesh_method(options))
        model.meshes[spec.name] = mesh
        for key, sn in add_mesh_sensors(mbs, mesh).items():
            model.sensors[f"mesh:{spec.name}:{key}"] = sn
        ratio *= pair.pinion.n_teeth / pair.gear.n_teeth
    model.gear_ratio = ratio
    # bearings
    for bm in train.bearings:
        body = model.shafts[bm.shaft]
        if not options.bearing_flexibility and options.shafts in FLEXIBLE_KINDS:
            law = BearingLaw(kxx=0.0, kyy=0.0, rigid=True, locating=tp.is_locating(train, bm.name))
        else:
            law = train_bearing_law(train, bm.name, op, options)
            if not options.bearing_flexibility:
                # a rigid shaft on three ideal supports is statically indeterminate (redundant
                # constraints): stiff penalty springs give its equal-stiffness limit instead
                law = BearingLaw(kxx=RIGID_SUPPORT_FACTOR * law.kxx, kyy=RIGID_SUPPORT_FACTOR * law.kyy,
                                 cxx=law.cxx, cyy=law.cyy, locating=law.locating,
                                 kzz=RIGID_SUPPORT_FACTOR * law.kzz, czz=law.czz)
        rigid_marker = bearing_model(law).seat_marker == "rigid"
        seat = body.seat_markers[bm.seat] if rigid_marker else body.seat_position_markers[bm.seat]
        brg = add_bearing(mbs, seat, law, spin_node=body.frame_node)
        if LAW_METHOD == "symbolic":
            symbolic_ripple(mbs, brg)
        add_bearing_sensor(mbs, brg)
        model.bearings[bm.name] = brg
    # engine torque + governor on the coupling seat of the input shaft, road load on the output shaft
    add_loads(model, mbs, engine_series, say)
    _add_spin_lock(model, mbs)
    return model


def pair_backlash(train: TrainParams, name: str, options: ModelOptions) -> float:
    """Normal backlash [m] of gear pair `name`: ``options.backlash`` (a number, or a mapping
    that names the pair), else the train file's (config.parts.pair_backlash)."""
    b = options.backlash
    if isinstance(b, Mapping):
        b = b.get(name)
    return float(tp.pair_backlash(train, name) if b is None else b)


def _add_spin_lock(model, mbs):
    """A constraint on the input gear's spin coordinate, active only for the
    static preload solve (the free rotation of the train makes the static
    problem singular otherwise); simulate.run switches it off afterwards."""

    ng = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ng, coordinate=0))
    mi = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=model.gears[model.input_gear].node, coordinate=5))
    model.spin_lock = mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mg, mi],
                                                                         activeConnector=True))
