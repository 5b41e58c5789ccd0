"""The per-step part of a gear mesh's law (gears.law): k, e and de/dt at the predicted end-of-step pinion angle.

:class:`SplitMeshStepUpdate` (method "step" of gears.mesh, the default) keeps the springs' stiffness at
the mean k0 and puts the time-varying part of k into the offset, evaluated at the predicted end-of-step
approach; :class:`MeshStepUpdate` (method "step-implicit") writes k(theta) itself into the springs once per
time step; :class:`MeshVariableUpdate` into the mesh's symbolic variables (method "symbolic"). In all three
the Newton iterations stay in C++. The stiffness comes from a physics.fourier_table.FourierTable of the law's
harmonics; the coast flank's writes are skipped while it is far open (MeshStepUpdate.coast_far_open),
which leaves the results bit-identical (tests/connectors/test_tooth_contact.py).
"""
from __future__ import annotations

import math

from exudyn_model.gears.law import MeshLaw, _harmonics, _prediction, contact_ramp_scalar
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
        self._coast_on = None  # the coast spring's activeConnector as last set here (None: not known)
        self._updater = None
        self.omega = 0.0

    def coefficients(self, mbs, h, configuration=None):
        """(k, e, de/dt) at the predicted end-of-step pinion roll angle (law module)."""
        th, w = self.reader.angle_rate(mbs, configuration)
        th, w = self.sense * th, self.sense * w
        self.omega = w  # the pinion's roll rate of this call [rad/s]
        x = self.z * (th + _prediction(h * w, self.z))
        k = self.k_of(x)
        if self.er > 0:
            return k, self.er * math.sin(x + self.phi), self.er * self.z * w * math.cos(x + self.phi)
        return k, 0.0, 0.0

    def resolved(self, h) -> bool:
        """True for a resolved time step of size h [s] (after coefficients(): a static solve's load step
        would advance the mesh phase by more than a quarter cycle, gears.law._prediction)."""
        return h > 0 and abs(self.z * h * self.omega) <= 0.5 * math.pi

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
        if state is None or not self.resolved(h):
            return False
        if self._coast_index is None:
            self._coast_index = tuple(mbs.GetNodeODE2Index(n) for n in self.coast_aux)
        q, v = state
        i0, i1 = self._coast_index
        return q[i0] - q[i1] + h * (v[i0] - v[i1]) - (self.b - e) < -self.open_gap

    def switch_coast(self, mbs, on: bool) -> None:
        """The coast spring's activeConnector, written when it changes: off while the flank is far open
        (coast_far_open; it would push 0 N), which spares Exudyn its law in every Newton iteration."""
        if self.coast is not None and self._coast_on is not on:
            mbs.SetObjectParameter(self.coast, "activeConnector", on)
            self._coast_on = on

    def __call__(self, mbs, t, h, configuration=None):
        k, e, ed = self.coefficients(mbs, h, configuration)
        far = configuration is None and self.coast_far_open(mbs, h, e)
        if configuration is None and self.resolved(h):
            self.switch_coast(mbs, not far)  # in a resolved time step only (a static solve sets it itself)
        self.set(mbs, k, e, ed, coast=not far)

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
        self._coast_on = None  # the static preload switches the coast flank itself (gears.mesh.linear_for_static)
        self(mbs, 0.0, 0.0, configuration)


class MeshVariableUpdate(MeshStepUpdate):
    """The per-step k, e, de/dt of MeshStepUpdate into the mesh's MeshVariables, not the springs."""
    variables: MeshVariables | None = None

    def set(self, mbs, k, e, ed, coast=True):
        self.variables.set(k, e, ed)


class SplitMeshStepUpdate(MeshStepUpdate):
    """MeshStepUpdate with the mesh stiffness split into its mean k0, in the springs' stiffness (constant:
    the once-per-run Jacobian stays exact for a closed flank), and the rest, explicit at the predicted
    end-of-step penetration p* of each flank (an implicit-explicit split, Ascher, Ruuth & Wetton 1995,
    SIAM J. Numer. Anal. 32, 797)::

        F = flank(k(theta), c, w, p, p')  ~  flank(k0, c, w, p + d, p'),   d = (k(theta) - k0) R(p*) / k0
        p* = p_n + h p'_n + h^2 / 2 p''_n          (the start-of-step approach and its rates)

    i.e. offset e - d (coast flank: b - e - d_c). Beyond the smoothing zone this is k0 p + (k - k0) p* + c p',
    off the implicit law by (k - k0)(p* - p) = O(h^3 d3p/dt3); in a separated flank R(p*) = 0 and the law is
    unchanged. It saves the second Newton iteration that the changing stiffness forces on the implicit form
    (measured with its error in docs/performance.md, "Rotor hot path, round 2"). The linear law (no contact
    loss) splits the same way with R(p) = p."""

    def __init__(self, mbs, mesh):
        super().__init__(mbs, mesh)
        law = mesh.law
        self.w, self.contact = law.contact_smoothing, law.contact_loss
        self.aux = mesh.aux_nodes
        self._index = None
        self._split = False  # True while the springs hold k0 (the split form)

    def __call__(self, mbs, t, h, configuration=None):
        upd = self._updater if self._updater is not None else step_updater(mbs)
        self._updater = upd
        state = upd.start_of_step_state(mbs) if configuration is None else None
        if self._index is None:  # the flanks' aux coordinates (known after Assemble)
            self._index = tuple(mbs.GetNodeODE2Index(n) for n in self.aux)
            if self.coast is not None:
                self._coast_index = tuple(mbs.GetNodeODE2Index(n) for n in self.coast_aux)
        k, e, ed = self.coefficients(mbs, h, configuration)
        if state is None or not self.resolved(h):
            # a refresh at a configuration or a static solve's load step: the implicit form (k itself in the
            # springs), whose static equilibrium needs no outer iteration; the split starts with the first
            # resolved time step, which gives the same force at the state it starts from
            MeshStepUpdate.set(self, mbs, k, e, ed)
            self._split = False
            return
        # a time step: the start-of-step approach of each flank predicted to the step's end,
        # inline with local names (this runs once per mesh and step):
        # p* = q[i0] - q[i1] + h (v[i0] - v[i1]) + h^2 / 2 (a[i0] - a[i1]) of the flank's aux coordinates
        q, v = state
        a = upd.start_of_step_acceleration(mbs)
        dk = (k - self.k0) / self.k0
        set_ = mbs.SetObjectParameter
        if not self._split:  # back from the implicit form: the constant stiffness of the split
            for spring in (self.spring, self.coast):
                if spring is not None:
                    set_(spring, "stiffness", self.k0)
            self._split = True
        i0, i1 = self._index
        hh = 0.5 * h * h
        p = q[i0] - q[i1] + h * (v[i0] - v[i1]) + hh * (a[i0] - a[i1]) - e
        set_(self.spring, "offset", e - dk * (contact_ramp_scalar(p, self.w) if self.contact else p))
        if self.er > 0:
            set_(self.spring, "velocityOffset", ed)
        if self.coast is None:
            return
        far = self.coast_far_open(mbs, h, e)
        self.switch_coast(mbs, not far)
        if far:
            return
        i0, i1 = self._coast_index
        gap = self.b - e
        p = q[i0] - q[i1] + h * (v[i0] - v[i1]) + hh * (a[i0] - a[i1]) - gap
        set_(self.coast, "offset", gap - dk * (contact_ramp_scalar(p, self.w) if self.contact else p))
        if self.er > 0:
            set_(self.coast, "velocityOffset", -ed)
