"""The per-step part of a gear mesh's law (gears.law): k, e and de/dt at the predicted end-of-step pinion angle.

:class:`MeshStepUpdate` writes them into the mesh's springs once per time step (method "step" of
gears.mesh; the Newton iterations stay in C++), :class:`MeshVariableUpdate` into its symbolic variables
(method "symbolic"). The stiffness comes from a physics.fourier_table.FourierTable of the law's
harmonics; the coast flank's writes are skipped while it is far open (MeshStepUpdate.coast_far_open),
which leaves the results bit-identical (tests/connectors/test_tooth_contact.py).
"""
from __future__ import annotations

import math

from exudyn_model.gears.law import MeshLaw, _harmonics, _prediction
from exudyn_model.gears.symbolic_law import MeshVariables
from exudyn_model.mbs.stepping import SpinReader, step_updater
from exudyn_model.physics.fourier_table import FourierTable

# [m] beyond the contact smoothing and twice the error amplitude: the coast flank's predicted penetration below
# which its per-step writes are skipped (an open coast flank pushes with exactly 0 N); 50 um covers any Newton
# correction of the predicted approach (h^2 |a| <= 1e-5 m even at 1e5 m/s^2, h = 1e-5 s)
COAST_SKIP_MARGIN = 50e-6


def stiffness_table(law: MeshLaw):
    """k(x) of `law` at the mesh phase x = z1 theta1 [rad] as a physics.fourier_table.FourierTable (the
    32-term sum costs ~10 us in Python, the table ~1 us; equal to 1e-13 of the harmonics' sum)."""
    harm = _harmonics(law)
    return FourierTable(law.k0, [h[0] for h in harm], [h[1] for h in harm])


class MeshStepUpdate:
    """Per-step update of stiffness, offset (= e) and velocityOffset (= de/dt)
    at the predicted end-of-step pinion roll angle theta + h*omega (coast
    flank: offset b - e, velocityOffset -de/dt); k from the mesh's stiffness_table."""
    def __init__(self, mbs, mesh):  # mesh: a gears.mesh.GearMesh handle
        self.reader = SpinReader(mbs, mesh.pinion_node)
        self.spring = mesh.spring
        self.coast = mesh.coast_spring
        law = mesh.law
        self.sense = mesh.geometry.drive_sense
        self.k0, self.z = law.k0, law.z_pinion
        self.k_of = stiffness_table(law)
        self.er, self.phi, self.b = law.error_amplitude, law.error_phase, law.backlash
        # the coast flank's parameters need no write while it is open with a margin (coast_far_open)
        self.coast_aux = mesh.coast_aux_nodes
        self.open_gap = law.contact_smoothing + 2 * law.error_amplitude + COAST_SKIP_MARGIN
        self._coast_index = None
        self._updater = None

    def coefficients(self, mbs, h, configuration=None):
        """(k, e, de/dt) at the predicted end-of-step pinion roll angle (law module)."""
        th, w = self.reader.angle_rate(mbs, configuration)
        th, w = self.sense * th, self.sense * w
        x = self.z * (th + _prediction(h * w, self.z))
        k = self.k_of(x)
        if self.er > 0:
            return k, self.er * math.sin(x + self.phi), self.er * self.z * w * math.cos(x + self.phi)
        return k, 0.0, 0.0

    def coast_far_open(self, mbs, h, e) -> bool:
        """True inside a time step if the coast flank stays open whatever its (not rewritten) offset:
        its predicted penetration delta_c + h delta_c' - (b - e) is below -(w + 2 e_r + margin). Its
        force is then exactly 0 (the contact law below -w), whichever e its offset was last written
        with (|e| <= e_r), so skipping the coast writes leaves the results bit-identical."""
        if self.coast is None:
            return False
        upd = self._updater if self._updater is not None else step_updater(mbs)
        self._updater = upd
        state = upd.start_of_step_state(mbs)
        if state is None or h <= 0:
            return False
        if self._coast_index is None:
            self._coast_index = tuple(mbs.GetNodeODE2Index(n) for n in self.coast_aux)
        q, v = state
        i0, i1 = self._coast_index
        return q[i0] - q[i1] + h * (v[i0] - v[i1]) - (self.b - e) < -self.open_gap

    def __call__(self, mbs, t, h, configuration=None):
        k, e, ed = self.coefficients(mbs, h, configuration)
        self.set(mbs, k, e, ed, coast=configuration is not None or not self.coast_far_open(mbs, h, e))

    def set(self, mbs, k, e, ed, coast=True):
        set_ = mbs.SetObjectParameter
        set_(self.spring, "stiffness", k)
        if self.er > 0:
            set_(self.spring, "offset", e)
            set_(self.spring, "velocityOffset", ed)
        if self.coast is not None and coast:
            set_(self.coast, "stiffness", k)
            if self.er > 0:
                set_(self.coast, "offset", self.b - e)
                set_(self.coast, "velocityOffset", -ed)

    def refresh(self, mbs, configuration):
        """Set the parameters for the state of ``configuration`` (no prediction)."""
        self(mbs, 0.0, 0.0, configuration)


class MeshVariableUpdate(MeshStepUpdate):
    """The per-step k, e, de/dt of MeshStepUpdate into the mesh's MeshVariables, not the springs."""
    variables: MeshVariables | None = None

    def set(self, mbs, k, e, ed, coast=True):
        self.variables.set(k, e, ed)
