"""Gear bodies on their shaft seats: mass properties, the body on a seat node, the hub joint.

A gear is a rigid body (Rxyz node, so the mesh connector can read its spin as a coordinate).
On a rotor shaft it sits on the seat's own Rxyz node (an ideal hub without a joint): by default
its mass, inertia and gyroscopic term are folded into the shaft's constant ObjectGenericODE2
matrices at the seat coordinates (:func:`fold_gear_into_rotor`; no body of its own, so the rotor
train's mass matrix stays constant), or (``fold=False``) it is an ObjectRigidBody on that node.
On an FFRF or rigid shaft it has its own node and an ideal (or elastic) hub joint to the seat
marker.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import exudyn as exu
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerBodyRigid,
                                  ObjectConnectorRigidBodySpringDamper, ObjectJointGeneric, ObjectRigidBody,
                                  VObjectConnectorRigidBodySpringDamper, VObjectJointGeneric, VObjectRigidBody)
from exudyn.utilities import RigidBodyInertia
import numpy as np

from exudyn_model.physics.gear_geometry import GearParams
from exudyn_model.shafts.base import ShaftBody


@dataclass(frozen=True)
class GearBody:
    """Handle of a gear in an Exudyn system: its body (for a gear folded into a rotor shaft: the
    shaft's ObjectGenericODE2) and Rxyz node, a rigid marker at its centre, its parameters,
    mass [kg] and polar inertia [kg m^2]."""

    body: int
    node: int
    marker: int
    params: GearParams
    mass: float
    polar_inertia: float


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


def add_gear(mbs, shaft: ShaftBody, seat: str, gear: GearParams, omega: float, gravity,
             fold: bool = True) -> GearBody:
    """Add gear `gear` on seat `seat` of `shaft` spinning at omega [rad/s] (module docstring);
    gravity [m/s^2] (global vector); fold: on a rotor shaft, fold the gear into the shaft's
    matrices (default) instead of a rigid body on the seat node."""
    m, Jz, Jx = gear_inertia(gear)
    if seat in shaft.seat_nodes and fold:  # rotor shaft: the gear becomes part of the shaft's matrices
        fold_gear_into_rotor(mbs, shaft, seat, m, Jx, Jz, omega, gravity)
        body = {"bodyNumber": shaft.body, "nodeNumber": shaft.seat_nodes[seat]}
        mg = shaft.seat_markers[seat]
    elif seat in shaft.seat_nodes:  # rotor shaft: the gear sits on its seat's Rxyz node (an ideal hub)
        body = add_gear_on_node(mbs, shaft.seat_nodes[seat], m, Jx, Jz, gravity)
        mg = shaft.seat_markers[seat]
    else:
        body = mbs.CreateRigidBody(inertia=RigidBodyInertia(mass=m, inertiaTensor=np.diag([Jx, Jx, Jz])),
                                   referencePosition=list(shaft.seat_positions[seat]),
                                   initialAngularVelocity=[0, 0, omega],
                                   nodeType=exu.NodeType.RotationRxyz, gravity=gravity, returnDict=True)
        mg = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0, 0, 0]))
        add_gear_hub(mbs, shaft.seat_markers[seat], mg)
    return GearBody(body["bodyNumber"], body["nodeNumber"], mg, gear, m, Jz)


def fold_gear_into_rotor(mbs, shaft: ShaftBody, seat: str, m, Jx, Jz, omega, gravity) -> None:
    """Add a rigid gear (mass m [kg], transverse and polar inertia Jx, Jz [kg m^2] about its
    centre at the seat centre) to the rotor shaft's ObjectGenericODE2 at the seat's six
    coordinates (u, theta_x, theta_y, theta_z): M += diag(m, m, m, Jx, Jx, Jz), D += Omega Jz
    (e_x e_y^T - e_y e_x^T) (the disc's gyroscopic term, J_t thdd_x + Omega J_p thd_y = M_x, the
    sign of the shaft's own G, shafts.rotor; Genta 2005, ch. 4), force += m g. This is the
    rigid body on an Rxyz node linearized in the tilts at the steady spin Omega = omega [rad/s],
    the approximation the rotor shaft itself makes (docs/rotor_body.md)."""
    if shaft.kind != "rotor":
        raise ValueError(f"fold_gear_into_rotor: shaft {shaft.name!r} is a {shaft.kind!r} shaft, not a rotor")
    node = shaft.seat_nodes[seat]
    nodes = [int(n) for n in mbs.GetObjectParameter(shaft.body, "nodeNumbers")]
    i = 6 * nodes.index(int(node))  # the seat nodes come first, six coordinates each (shafts.rotor)
    M = np.array(mbs.GetObjectParameter(shaft.body, "massMatrix").Convert2DenseMatrix(), float)
    D = np.array(mbs.GetObjectParameter(shaft.body, "dampingMatrix").Convert2DenseMatrix(), float)
    f = np.array(mbs.GetObjectParameter(shaft.body, "forceVector"), float).ravel()
    M[i:i + 6, i:i + 6] += np.diag([m, m, m, Jx, Jx, Jz])
    D[i + 3, i + 4] += omega * Jz
    D[i + 4, i + 3] -= omega * Jz
    mbs.SetObjectParameter(shaft.body, "massMatrix", M)
    mbs.SetObjectParameter(shaft.body, "dampingMatrix", D)
    g = np.asarray(gravity, float)
    if np.any(g):
        if f.size == 0:
            f = np.zeros(len(M))
        f[i:i + 3] += m * g
        mbs.SetObjectParameter(shaft.body, "forceVector", f)


def add_gear_on_node(mbs, node, m, Jx, Jz, gravity):
    """A rigid gear body on an existing Rxyz node (centre of mass at the node)."""
    ob = mbs.AddObject(ObjectRigidBody(nodeNumber=node, physicsMass=m, physicsInertia=[Jx, Jx, Jz, 0.0, 0.0, 0.0],
                                       visualization=VObjectRigidBody(show=False)))
    if np.any(gravity):
        mbs.AddLoad(LoadMassProportional(markerNumber=mbs.AddMarker(MarkerBodyMass(bodyNumber=ob)),
                                         loadVector=list(gravity)))
    return {"bodyNumber": ob, "nodeNumber": node}


def add_gear_hub(mbs, seat_marker, gear_marker, stiffness=None, damping=None):
    """Connect a rigid gear body to its shaft seat.

    ``seat_marker`` and ``gear_marker`` are rigid-body markers (position +
    orientation) at the same point. With ``stiffness=None`` an ideal joint
    (``ObjectJointGeneric``, all 6 axes constrained) is used; otherwise an
    ``ObjectConnectorRigidBodySpringDamper`` with the 6x6 ``stiffness``
    [N/m, N m/rad] and ``damping`` [N s/m, N m s/rad] matrices, expressed in
    the seat frame. Both markers rotate with the shaft, so the relative
    rotation stays small and no angle wraps. Returns the object index.
    """
    if stiffness is None:
        if damping is not None:
            raise ValueError("add_gear_hub: damping needs a stiffness (rigid hub has none)")
        return mbs.AddObject(ObjectJointGeneric(markerNumbers=[seat_marker, gear_marker],
                                                constrainedAxes=[1] * 6,
                                                visualization=VObjectJointGeneric(show=False)))
    K = np.asarray(stiffness, float)
    D = np.zeros((6, 6)) if damping is None else np.asarray(damping, float)
    if K.shape != (6, 6) or D.shape != (6, 6):
        raise ValueError("add_gear_hub: stiffness and damping must be 6x6 matrices")
    if np.any(np.linalg.eigvalsh(0.5 * (K + K.T)) <= 0.0):
        raise ValueError("add_gear_hub: stiffness must be symmetric positive definite")
    return mbs.AddObject(ObjectConnectorRigidBodySpringDamper(
        markerNumbers=[seat_marker, gear_marker], stiffness=K.tolist(), damping=D.tolist(),
        visualization=VObjectConnectorRigidBodySpringDamper(show=False)))
