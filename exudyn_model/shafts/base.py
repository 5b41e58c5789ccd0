"""The one handle every shaft body returns, and the seat-ring node picker.

Every shaft kind (stationary-frame rotor, FFRF, rigid) is built from the same
:class:`fem.pipeline.ReducedShaft` and exposes a rigid marker and a position marker at
every seat centre; connectors only ever see those markers, so the rest of the train does
not know which kind a shaft is.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SHAFT_BODY_KINDS = ("ffrf", "rigid", "rotor")


def ring_quadrant_nodes(nodes: np.ndarray, ring: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Four nodes of `ring` closest to 0, 90, 180, 270 deg about the z axis
    through `center` (a symmetric subset that represents the rigid ring)."""
    d = nodes[ring] - center
    phi = np.arctan2(d[:, 1], d[:, 0])
    picks = []
    for target in (0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi):
        diff = np.abs(np.angle(np.exp(1j * (phi - target))))
        picks.append(ring[int(np.argmin(diff))])
    picks = np.array(picks)
    if len(set(picks.tolist())) != 4:
        raise ValueError("seat ring has too few nodes for a four-node marker")
    return picks


@dataclass
class ShaftBody:
    """A shaft in an Exudyn system and its seat markers.

    kind: "ffrf", "rigid" or "rotor" (exudyn_model.shafts.rotor); mass [kg]; polar_inertia about the shaft axis
    [kg m^2]; frame_node: rigid-body node (FFRF frame or rigid
    body node); modal_node: FFRF modal coordinates node (None when rigid);
    seat_markers: seat -> rigid marker at the seat centre; seat_position_markers:
    seat -> position marker; seat_positions: seat -> global reference position [m];
    frame: FFRF floating frame ("mean_axis" | "interface"; "" when rigid);
    mode_basis: the (3N x m) basis of the FFRF object (local displacements
    u = mode_basis q relative to the frame; None when rigid); seat_nodes: seat ->
    Rxyz node of the seat masters ("rotor" only; a gear may sit on it directly);
    interior_coupling: the A of a rotor shaft whose Exudyn modal coordinates are
    eta' = eta + A s_b (exudyn_model.shafts.rotor.interior_decoupling; None: they are eta).
    """

    name: str
    kind: str
    body: int
    frame_node: int
    modal_node: int | None
    mass: float
    polar_inertia: float = 0.0
    seat_markers: dict = field(default_factory=dict)
    seat_position_markers: dict = field(default_factory=dict)
    seat_positions: dict = field(default_factory=dict)
    seat_mesh_nodes: dict = field(default_factory=dict)
    frame: str = ""
    mode_basis: np.ndarray | None = None
    seat_nodes: dict = field(default_factory=dict)
    interior_coupling: np.ndarray | None = None

    def reduction_coordinates(self, s) -> np.ndarray:
        """The shaft's coordinates as its reduction defines them from Exudyn's (rotor: [s_b, eta] from
        [s_b, eta'], eta = eta' - A s_b; unchanged for other kinds or without interior_coupling);
        s: (n,) or (n_samples, n) [SI]."""
        s = np.array(s, float)
        A = self.interior_coupling
        if A is None:
            return s
        nb = A.shape[1]
        if s.shape[-1] != nb + A.shape[0]:
            raise ValueError(f"shaft {self.name!r}: coordinates of size {s.shape[-1]}, expected {nb + A.shape[0]}")
        s[..., nb:] -= s[..., :nb] @ A.T
        return s
