"""gears.step_update.SplitMeshStepUpdate (method "step", the default): the mesh stiffness's time-varying
part explicit at the predicted penetration, its mean k0 implicit. Reference: the implicit per-step form
(method "step-implicit", k(theta) written into the springs), itself checked against the closed forms in
test_tooth_contact.py; and the time-step error of that reference, which the split must stay far below."""
import math

import exudyn as exu
from exudyn.itemInterface import (LoadTorqueVector, MarkerNodeCoordinate, MarkerNodeRigid, NodePointGround,
                                  NodeRigidBodyRxyz, ObjectConnectorCoordinate, ObjectRigidBody)
import numpy as np
import pytest

from exudyn_model.config import parts as tp
from exudyn_model.config.params import load_train
from exudyn_model.gears.law import MeshGeometry, MeshLaw
from exudyn_model.gears.mesh import add_gear_mesh, add_mesh_sensors
from exudyn_model.mbs.solve import Progress, SolverSettings, solve_dynamic
from exudyn_model.mbs.stepping import step_updater
from exudyn_model.physics.gear_stiffness import MeshStiffness

MODULE, Z1, Z2, ALPHA = 9e-3, 33, 26, math.radians(20.0)
RB1, RB2 = MODULE * Z1 / 2 * math.cos(ALPHA), MODULE * Z2 / 2 * math.cos(ALPHA)
K0, F0 = 1e9, 2e4  # mean mesh stiffness [N/m], mean mesh force [N]: 20 um penetration
W1 = 50.0  # pinion speed [rad/s]: mesh frequency z1 w1 / 2 pi = 263 Hz, 0.3 of the mesh mode (890 Hz)


def _law(contact=True, error=4e-6):
    """The paper train's pair-1 TVMS (32 harmonics, k between 0.62 and 1.22 k0; physics.gear_stiffness) scaled
    to K0, a 4 um mesh error and the contact law with a 100 um backlash (or the linear law)."""
    k0, a, b = MeshStiffness(tp.gear_pair(load_train(), "pair1")).fourier(32)
    return MeshLaw(k0=K0, z_pinion=Z1, cos_coeffs=tuple(a * K0 / k0), sin_coeffs=tuple(b * K0 / k0),
                   error_amplitude=error, damping=2e3, contact_loss=contact, backlash=1e-4 if contact else 0.0)


def _pair(law, method):
    """A heavy pinion at W1 driving a gear of 0.4 kg m^2 against a load torque F0 rb2, both spins free."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    nodes = []
    # the gear starts turned back by the loaded penetration F0 / K0 along the line of action
    for x, J, w, phi in ((0.0, 1e3, W1, 0.0), (MODULE * (Z1 + Z2) / 2, 0.4, -RB1 * W1 / RB2, F0 / K0 / RB2)):
        n = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=[x, 0, 0, 0, 0, 0],
                                          initialCoordinates=[0, 0, 0, 0, 0, phi],
                                          initialVelocities=[0, 0, 0, 0, 0, w]))
        mbs.AddObject(ObjectRigidBody(nodeNumber=n, mass=10.0, inertia=[J, J, J, 0, 0, 0]))
        for c in range(5):
            mbs.AddObject(ObjectConnectorCoordinate(markerNumbers=[
                ground, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=c))]))
        nodes.append(n)
    mesh = add_gear_mesh(mbs, nodes[0], nodes[1], law, MeshGeometry(RB1, RB2, ALPHA), method=method)
    sensors = add_mesh_sensors(mbs, mesh)
    for n, T in zip(nodes, (F0 * RB1, F0 * RB2)):  # drive torque on the pinion, load torque on the gear
        mbs.AddLoad(LoadTorqueVector(markerNumber=mbs.AddMarker(MarkerNodeRigid(nodeNumber=n)), loadVector=[0, 0, T]))
    mbs.Assemble()
    step_updater(mbs).refresh(mbs)
    return mbs, mesh, sensors


def _run(law, method, h=1e-5, t_end=0.03):
    mbs, mesh, sensors = _pair(law, method)
    st = SolverSettings(t_end=t_end, step=h, output_step=2e-5)
    out = solve_dynamic(mbs, st, Progress(t_end))
    assert out.completed, out.message
    F = np.asarray(mbs.GetSensorStoredData(sensors["force"]))[:, 1]
    return F, mbs.sys["dynamicSolver"].it.newtonStepsCount / st.n_steps


@pytest.mark.parametrize("contact, error", [(True, 4e-6), (False, 4e-6), (True, 80e-6)])
def test_split_equals_the_implicit_law_far_below_its_time_step_error(contact, error):
    """In contact throughout (4 um mesh error; the linear law alike) and with separations (80 um: the drive
    flank opens 1.3 % of the time): off the implicit law by less than 0.1 % RMS and less than a fifth of the
    implicit law's own change when h is halved (measured 0.0025 % vs 0.1 %, and 0.07 % vs 0.76 %), in about
    one Newton iteration per step instead of 1.7-1.9."""
    law = _law(contact, error)
    F_split, it_split = _run(law, "step")
    F_impl, it_impl = _run(law, "step-implicit")
    F_fine, _ = _run(law, "step-implicit", h=5e-6)
    keep = slice(len(F_split) // 5, None)  # after the start transient
    rms = np.sqrt(np.mean(F_impl[keep] ** 2))
    split_off = np.sqrt(np.mean((F_split[keep] - F_impl[keep]) ** 2)) / rms
    h_error = np.sqrt(np.mean((F_impl[keep] - F_fine[keep]) ** 2)) / rms
    assert F_impl[keep].std() > 0.05 * rms  # the TVMS and the error do excite the mesh
    assert split_off < 1e-3 and split_off < 0.2 * h_error, (split_off, h_error)
    assert it_split < it_impl - 0.3, (it_split, it_impl)  # what the split is for
    if contact:
        assert F_split.min() >= 0.0  # the contact law never pulls


def test_static_start_is_the_implicit_one():
    """A refresh (the static preload's and the initial state's) writes the implicit form: the same spring
    parameters as method "step-implicit" at the same state."""
    law = _law()
    params = {}
    for method in ("step", "step-implicit"):
        mbs, mesh, _ = _pair(law, method)
        params[method] = [mbs.GetObjectParameter(s, p) for s in (mesh.spring, mesh.coast_spring)
                          for p in ("stiffness", "offset", "velocityOffset")]
    assert params["step"] == params["step-implicit"]
