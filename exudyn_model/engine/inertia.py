"""The engine's rotating inertia on the transmission input, in every engine mode
(issue 11, item 2; docs/system_model.md "Engine torque, speed holding and road load").

One drive line for the three engine modes: engine inertia J_e - flexible coupling
([coupling] of the train file) - input shaft seat C.

* analytic and two-stage: a rigid engine body of polar inertia J_e on the crank
  axis at seat C (``add_engine_body``), its five other coordinates held (the
  crank's main bearings), joined to seat C by the same coupling element as the
  coupled engine (engine.flexible_coupling.add_coupling). The engine torque series
  (Eq. 1, or the two-stage flange torque) and the governor act on this body.
* coupled: the multibody engine's own crankshaft, rods and pistons, plus the
  flywheel bolted to the crank flange (engine_coupling_coupled).

J_e = crankshaft + flywheel + rotating share of the rods + cycle mean of the
reciprocating masses (``EngineInertia``): the constant part of the engine's
variable inertia J(alpha) = J_0 + sum_cyl m_rec (ds/dalpha)^2, whose mean over a
cycle is m_rec r^2 / 2 per cylinder (first order in r/l); its fluctuating part is
already in the torque, as the reciprocating inertia torque of Eq. 1 at constant
speed (physics.engine, the "variable inertia" of the paper's section 2.1).

Closed form of the drive-line mode (``two_inertia_frequency``): engine J_e and the
transmission reflected to the input J_t = sum_shafts J_s (omega_s / omega_in)^2 on
a torsional spring k_t, the meshes rigid:
omega^2 = k_t (1/J_e + 1/J_t), mode shape theta_e / theta_t = -J_t / J_e.

No Exudyn import at module level.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
import math

import exudyn as exu
from exudyn.itemInterface import (MarkerBodyRigid, MarkerNodeCoordinate, MarkerNodeRigid, NodePointGround,
                                  NodeRigidBodyRxyz, ObjectConnectorCoordinate, ObjectGenericODE2, VNodeRigidBodyRxyz,
                                  VObjectGenericODE2)
from exudyn.utilities import RigidBodyInertia
import numpy as np

from exudyn_model.config import parts as tp
from exudyn_model.engine.flexible_coupling import add_coupling
from exudyn_model.engine.system import engine_from_train
from fem.crankshaft_mass import mass_properties


@dataclass(frozen=True)
class EngineInertia:
    """Rotating inertia of the engine about the crank axis [kg m^2] (module docstring).

    crankshaft: polar inertia of the crankshaft (fem.crankshaft_mass.mass_properties of the
    [crankshaft] geometry, or the FFRF crank's reduced model); flywheel: [engine]
    flywheel_inertia_kgm2; rods_rotating: n m_rot r^2 (big-end share of the rods);
    reciprocating_mean: n m_rec r^2 / 2 (cycle mean); flywheel_mass [kg]."""
    crankshaft: float
    flywheel: float
    rods_rotating: float
    reciprocating_mean: float
    flywheel_mass: float = 0.0

    @property
    def total(self) -> float:
        return self.crankshaft + self.flywheel + self.rods_rotating + self.reciprocating_mean

    def as_dict(self) -> dict:
        return {**asdict(self), "total": self.total}


def engine_inertia(train, crankshaft_inertia: float | None = None) -> EngineInertia:
    """EngineInertia of the engine of `train` (params.TrainParams); crankshaft_inertia
    [kg m^2]: the crankshaft's polar inertia if known (e.g. of a built crank body),
    else the closed-form value of the train's [crankshaft] geometry."""
    if crankshaft_inertia is None:
        engine, geometry, _ = engine_from_train(train)
        crankshaft_inertia = float(mass_properties(geometry).polar_inertia)
    else:
        engine = tp.engine_params(train)
    Jf, mf = tp.flywheel_params(train)
    n, r = engine.n_cylinders, engine.crank_radius
    return EngineInertia(float(crankshaft_inertia), Jf, n * engine.rotating_mass * r ** 2,
                         0.5 * n * engine.reciprocating_mass * r ** 2, mf)


def two_inertia_frequency(J_e: float, J_t: float, k: float) -> float:
    """Natural frequency [Hz] of two inertias J_e, J_t [kg m^2] on a torsional spring
    k [N m/rad], both free: sqrt(k (1/J_e + 1/J_t)) / (2 pi)."""
    if not (J_e > 0 and J_t > 0 and k > 0):
        raise ValueError(f"inertias and stiffness must be > 0, got {J_e!r}, {J_t!r}, {k!r}")
    return math.sqrt(k * (1.0 / J_e + 1.0 / J_t)) / (2.0 * math.pi)


@dataclass
class EngineBody:
    """Handles of the rigid engine body (``add_engine_body``): node (Rxyz, spin =
    coordinate 5), body, marker (rigid, at the body centre), coupling (object index),
    inertia (EngineInertia)."""
    node: int
    body: int
    marker: int
    coupling: int
    inertia: EngineInertia

    @property
    def meta(self) -> dict:
        return {"engine_inertia_kgm2": self.inertia.as_dict()}


def add_engine_body(mbs, position, omega: float, inertia: EngineInertia, seat_marker: int, coupling,
                    constant_mass: bool = False) -> EngineBody:
    """The engine as one rigid body on the crank axis through `position` (the centre
    of the input shaft's coupling seat) [m], spinning at `omega` [rad/s] about global
    z, polar inertia inertia.total; translations and tilts held (the crank's main
    bearings and thrust support, ``ObjectConnectorCoordinate`` to ground), joined to
    `seat_marker` by the flexible coupling `coupling` (params.CouplingParams,
    engine.flexible_coupling.add_coupling: zero-length, engine marker first).
    constant_mass: the body as an ObjectGenericODE2 with the constant mass matrix
    diag(m, m, m, J/2, J/2, J) on its Rxyz node: with the tilts held at zero the rigid
    body's equations are exactly these (no velocity terms for a spin about z), and a
    system whose bodies all have constant mass matrices lets Exudyn reuse M
    (docs/performance.md)."""
    J = inertia.total
    if not J > 0:
        raise ValueError(f"engine inertia must be > 0 kg m^2, got {J!r}")
    mass = max(inertia.flywheel_mass, 1.0)  # held in translation: the mass does not enter the dynamics
    if constant_mass:
        node = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[*(float(v) for v in position), 0.0, 0.0, 0.0],
                                             initialVelocities=[0.0, 0.0, 0.0, 0.0, 0.0, float(omega)],
                                             visualization=VNodeRigidBodyRxyz(show=False)))
        M = np.diag([mass] * 3 + [0.5 * J, 0.5 * J, J])
        body = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[node], massMatrix=M,
                                               visualization=VObjectGenericODE2(show=False)))
        marker = mbs.AddMarker(MarkerNodeRigid(nodeNumber=node))
    else:
        r = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=mass, inertiaTensor=np.diag([0.5 * J, 0.5 * J, J])),
                                referencePosition=[float(v) for v in position],
                                initialAngularVelocity=[0.0, 0.0, omega], nodeType=exu.NodeType.RotationRxyz,
                                returnDict=True)
        node, body = r["nodeNumber"], r["bodyNumber"]
        marker = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[0.0, 0.0, 0.0]))
    ng = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    mg = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ng, coordinate=0))
    for c in range(5):
        mc = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
        mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[mg, mc]))
    cpl = add_coupling(mbs, marker, seat_marker, coupling, 0.0)
    return EngineBody(node, body, marker, cpl, inertia)
