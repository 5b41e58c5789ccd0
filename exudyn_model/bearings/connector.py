"""Bearing models between a shaft seat and the ground (paper Eq. 10, Fig. 11-2), one interface.

Each model realises a :class:`~exudyn_model.bearings.law.BearingLaw` in Exudyn:

* :class:`RigidSupport` - ideal support (paper Fig. 16 b): ``ObjectJointSpherical`` with
  ``constrainedAxes = [1, 1, locating]`` (the tilt stays free like in a ball bearing);
* :class:`RadialBushing` - one ``ObjectConnectorCartesianSpringDamper`` with the ground marker
  first (global axes), radial and axial stiffness at the seat centre (the paper's Eq. 10);
* :class:`TiltBushing` - the same plus two Cartesian spring-dampers at points on the shaft
  axis at -+ arm from the seat (``tilt_split``): wrap-free, and since points on the spin axis
  have no spin velocity, the damping acts on the tilt rate only (a RigidBodySpringDamper's
  damping would act on the angular velocity, whose x, y components are w_spin * tilt for a
  tilted spinning shaft: a spurious cross-coupled torque, docs/connectors.md);
* :class:`~exudyn_model.bearings.bushing.MatrixBushing` - the full 6x6 Eq. 8 matrices.

:func:`bearing_model` picks the model a law asks for (the first of ``MODELS`` that accepts it);
a new model is one class with ``accepts(law)`` and ``add(...)`` plus one entry in ``MODELS``.
The ball-pass ripple is updated once per time step (``RippleUpdate``) at the predicted
end-of-step phase; the Newton iterations stay in C++.
"""
from __future__ import annotations

from typing import Protocol

from exudyn.itemInterface import (ObjectConnectorCartesianSpringDamper, ObjectJointSpherical,
                                  VObjectConnectorCartesianSpringDamper, VObjectJointSpherical)
import numpy as np

from exudyn_model.bearings.base import Bearing, RippleUpdate, ground_marker, reference_position
from exudyn_model.bearings.bushing import MatrixBushing
from exudyn_model.bearings.law import BearingLaw, tilt_split
from exudyn_model.mbs.stepping import step_updater


class BearingModel(Protocol):
    """One kind of bearing in Exudyn. ``seat_marker``: the seat marker it needs ("rigid" or
    "position")."""

    kind: str
    seat_marker: str

    @staticmethod
    def accepts(law: BearingLaw) -> bool: ...

    def add(self, mbs, seat_marker, law: BearingLaw, p0, spin_node=None, tilt_markers=None) -> Bearing: ...


def _spring(mbs, mg, mk, k, c):
    return mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[mg, mk], stiffness=[float(x) for x in k], damping=[float(x) for x in c],
        visualization=VObjectConnectorCartesianSpringDamper(show=False)))


def _with_ripple(mbs, bearing: Bearing, springs, spin_node) -> Bearing:
    if bearing.law.has_ripple:
        upd = RippleUpdate(mbs, bearing, springs, spin_node)
        upd.apply(mbs, upd.phase0(mbs))
        step_updater(mbs).add(upd)
        bearing.ripple = upd
    return bearing


class RigidSupport:
    """Ideal support. JointSpherical's Force (ground marker first) is the load on the bearing in
    a dynamic run and its negative after a static solve (both measured,
    tests/connectors/test_connectors.py): force_sign +1, static_force_sign -1."""

    kind, seat_marker = "rigid", "position"

    @staticmethod
    def accepts(law: BearingLaw) -> bool:
        return law.rigid

    def add(self, mbs, seat_marker, law, p0, spin_node=None, tilt_markers=None) -> Bearing:
        mg = ground_marker(mbs, p0)
        obj = mbs.AddObject(ObjectJointSpherical(markerNumbers=[mg, seat_marker],
                                                 constrainedAxes=[1, 1, int(law.locating)],
                                                 visualization=VObjectJointSpherical(show=False)))
        return Bearing(law, self.kind, [obj], [mg], seat_marker, force_sign=1.0, static_force_sign=-1.0)


class RadialBushing:
    """Radial (and axial) spring-damper at the seat centre: k (p_seat - p_ground) is the load."""

    kind, seat_marker = "cartesian", "position"

    @staticmethod
    def accepts(law: BearingLaw) -> bool:
        return not law.rigid and law.tilt_stiffness == 0 and law.tilt_damping == 0 and not law.has_matrix

    def add(self, mbs, seat_marker, law, p0, spin_node=None, tilt_markers=None) -> Bearing:
        mg = ground_marker(mbs, p0)
        K, D = law.stiffness_vector()[:3], law.damping_vector()[:3]
        b = Bearing(law, self.kind, [_spring(mbs, mg, seat_marker, K, D)], [mg], seat_marker)
        return _with_ripple(mbs, b, [(K, D)], spin_node)


class TiltBushing:
    """Centre spring plus two axial points carrying the tilt stiffness (``tilt_split``)."""

    kind, seat_marker = "tilt", "position"

    @staticmethod
    def accepts(law: BearingLaw) -> bool:
        return not law.rigid and (law.tilt_stiffness > 0 or law.tilt_damping > 0)

    def add(self, mbs, seat_marker, law, p0, spin_node=None, tilt_markers=None) -> Bearing:
        if tilt_markers is None or len(tilt_markers) != 2:
            raise ValueError("add_bearing: tilt_stiffness/tilt_damping > 0 need tilt_markers = "
                             "(m_minus, m_plus), position markers on the shaft axis at the seat "
                             "centre -+ arm along z")
        mg = ground_marker(mbs, p0)
        pm, pp = (reference_position(mbs, m) for m in tilt_markers)
        ps = reference_position(mbs, seat_marker)
        arm = 0.5 * float(np.linalg.norm(pp - pm))
        d = (pp - pm) / max(2 * arm, 1e-300)
        if arm <= 0 or abs(d[2]) < 1 - 1e-9 or d[2] < 0 or \
                np.linalg.norm(0.5 * (pm + pp) - ps) > 1e-9 + 1e-6 * arm:
            raise ValueError("add_bearing: tilt_markers must lie on the shaft axis (global z) "
                             "symmetrically about the seat marker, m_minus at -z, m_plus at +z")
        kc, cc, kp, cp = tilt_split(law, arm)
        objs, gms = [_spring(mbs, mg, seat_marker, kc, cc)], [mg]
        for m, p in zip(tilt_markers, (pm, pp)):
            gm = ground_marker(mbs, p0 + (p - ps))
            objs.append(_spring(mbs, gm, m, kp, cp))
            gms.append(gm)
        b = Bearing(law, self.kind, objs, gms, seat_marker)
        return _with_ripple(mbs, b, [(kc, cc), (kp, cp), (kp, cp)], spin_node)


MODELS: tuple = (MatrixBushing, RigidSupport, TiltBushing, RadialBushing)


def bearing_model(law: BearingLaw) -> BearingModel:
    """The first model of ``MODELS`` that accepts `law`."""
    for cls in MODELS:
        if cls.accepts(law):
            return cls()
    raise ValueError(f"no bearing model accepts {law!r}")


def add_bearing(mbs, seat_marker, law: BearingLaw, ground_position=None, spin_node=None,
                tilt_markers=None) -> Bearing:
    """Add the bearing model of `law` between ``seat_marker`` (the marker kind the model's
    ``seat_marker`` names: position, or rigid for a matrix law) and the ground.

    ground_position: global point [m] of the bearing centre; default: the
    seat marker's reference position (zero force in the reference state).
    spin_node: rigid-body node of the shaft (or of a gear on it) whose spin
    sets the ripple phase; required for an angle-based ripple
    (law.ball_pass_order > 0). tilt_markers: (m_minus, m_plus) position
    markers on the shaft axis at the seat centre -+ arm*e_z, required when
    law.tilt_stiffness or tilt_damping > 0. Returns a :class:`Bearing` handle.
    """
    p0 = reference_position(mbs, seat_marker) if ground_position is None else \
        np.asarray(ground_position, float).ravel()
    if p0.size != 3 or not np.all(np.isfinite(p0)):
        raise ValueError("add_bearing: ground_position must be a finite 3-vector [m]")
    if law.ball_pass_order > 0 and law.has_ripple and spin_node is None:
        raise ValueError("add_bearing: an angle-based ripple (ball_pass_order > 0) needs spin_node")
    return bearing_model(law).add(mbs, seat_marker, law, p0, spin_node, tilt_markers)
