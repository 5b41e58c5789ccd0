"""Gear bodies on their shaft seats: mass properties, the body on a seat node, the hub joint.

A gear is a rigid body (Rxyz node, so the mesh connector can read its spin as a coordinate).
On a rotor shaft it sits on the seat's own Rxyz node (an ideal hub without a joint); on an
FFRF or rigid shaft it has its own node and an ideal (or elastic) hub joint to the seat marker.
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
    """Handle of a gear in an Exudyn system: its body and Rxyz node, a rigid marker at its
    centre, its parameters, mass [kg] and polar inertia [kg m^2]."""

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


def add_gear(mbs, shaft: ShaftBody, seat: str, gear: GearParams, omega: float, gravity) -> GearBody:
    """Add gear `gear` on seat `seat` of `shaft` spinning at omega [rad/s] (module docstring);
    gravity [m/s^2] (global vector)."""
    m, Jz, Jx = gear_inertia(gear)
    if seat in shaft.seat_nodes:  # rotor shaft: the gear sits on its seat's Rxyz node (an ideal hub)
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
