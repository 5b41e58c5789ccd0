"""The rotor train's fast path (issue 13 items 1-2) against the path before it.

Fast path (the default): the gears folded into the rotor shafts' constant matrices
(gears.hub.fold_gear_into_rotor), the engine body with a constant mass matrix, the engine's
coupling log from sensors. Reference: the same build with the gears as ObjectRigidBody on the
seat nodes and the engine as a rigid body (system.build.FOLD_GEARS = False,
engine.drive.CONSTANT_MASS_ENGINE = False), i.e. the train as it was. The C++ form of the laws
(system.build.LAW_METHOD = "symbolic": gears.symbolic_law, bearings.base.SymbolicRipple)
against the per-step parameter path of the default. And for the folding alone: Exudyn's own
linearization of the rigid gear body on the spinning seat node.
"""
import numpy as np
import pytest

exu = pytest.importorskip("exudyn")

import exudyn_model.bearings.base as bearing_base  # noqa: E402
import exudyn_model.engine.drive as drive  # noqa: E402
from exudyn_model.config import parts as tp  # noqa: E402
from exudyn_model.config.params import load_train  # noqa: E402
from exudyn_model.gears.hub import add_gear  # noqa: E402
from exudyn_model.mbs.solve import SolverSettings  # noqa: E402
from exudyn_model.shafts.reduce import reduce_train_shaft  # noqa: E402
import exudyn_model.shafts.rotor as rotor  # noqa: E402
from exudyn_model.shafts.rotor import add_rotor_shaft  # noqa: E402
from exudyn_model.system.animation import add_animation_sensors  # noqa: E402
import exudyn_model.system.build as build  # noqa: E402
from exudyn_model.system.options import ModelOptions  # noqa: E402
from exudyn_model.system.simulate import run  # noqa: E402

T_END = 0.01


VARIANTS = {"fast": ("step", True, True), "old": ("step", False, False), "symbolic": ("symbolic", True, True),
            "implicit": ("step-implicit", True, True), "perstep": ("step", True, True),
            "coupled": ("step", True, True)}


def _run(variant: str):
    saved = (build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE, bearing_base.RIPPLE_MAX_HOLD,
             rotor.DECOUPLE_INTERIOR)
    build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE = VARIANTS[variant]
    if variant == "perstep":  # the bearing ripple updated in every step
        bearing_base.RIPPLE_MAX_HOLD = 1
    if variant == "coupled":  # the rotor shafts' modal coordinates as the reduction has them
        rotor.DECOUPLE_INTERIOR = False
    try:
        model = build.build_train(load_train(), ModelOptions(shafts="rotor"))
        add_animation_sensors(model)  # the shafts' coordinates too (shaft:<name>:q)
        return model, run(model, SolverSettings(t_end=T_END), progress=False)
    finally:
        (build.LAW_METHOD, build.FOLD_GEARS, drive.CONSTANT_MASS_ENGINE, bearing_base.RIPPLE_MAX_HOLD,
         rotor.DECOUPLE_INTERIOR) = saved


@pytest.fixture(scope="module")
def runs():
    return {v: _run(v) for v in VARIANTS}


def _rel(a, b):
    """RMS of the difference over the fluctuation (std) of the reference a."""
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.std(a))


def _mesh_and_bearing_errors(ref, new):
    """({pair: RMS of the mesh-force difference over the reference's RMS}, the largest _rel of the bearing
    forces that fluctuate by more than 1 N) of two runs."""
    mesh = {}
    for pair in ("pair1", "pair2"):
        a, b = ref[f"mesh:{pair}:force"], new[f"mesh:{pair}:force"]
        mesh[pair] = float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(a ** 2)))
    worst = max(_rel(ref[k], new[k]) for k in ref.signals if k.startswith("bearing:") and np.std(ref[k]) > 1.0)
    return mesh, worst


def test_fast_path_mesh_and_bearing_forces_equal_the_old_path(runs):
    """Default train, 10 ms from the static preload: the mesh forces of both pairs within 0.1 %
    of their RMS (the issue's bound; measured 0.06 % over 20 ms) and 0.5 % of their fluctuation
    (measured <= 0.14 %), every bearing force within 1 % of its fluctuation (measured <= 0.15 %),
    the engine torque and coupling loads within 0.1 % of their fluctuation. The differences come
    from the folded gears' gyroscopic term at the steady spin (docs/performance.md)."""
    (_, new), (_, old) = runs["fast"], runs["old"]
    assert new.completed and old.completed
    assert np.array_equal(new.t, old.t)
    rel = {}
    for pair in ("pair1", "pair2"):
        a, b = old[f"mesh:{pair}:force"], new[f"mesh:{pair}:force"]
        assert np.std(a) > 1e3  # a real dynamic signal
        assert np.sqrt(np.mean((a - b) ** 2)) < 1e-3 * np.sqrt(np.mean(a ** 2)), pair
        rel[pair] = _rel(a, b)
    assert max(rel.values()) < 5e-3, rel
    for name in old.meta["bearings"]:
        for c in "xyz":
            a, b = old[f"bearing:{name}:F{c}"], new[f"bearing:{name}:F{c}"]
            if np.std(a) > 1.0:
                rel[f"{name}{c}"] = _rel(a, b)
    for key in ("engine:torque", "coupling:Fx", "coupling:Fy"):
        rel[key] = _rel(old[key][:-1], new[key][:-1])  # the old log had no sample for the final state
    assert max(v for k, v in rel.items() if k.startswith("B")) < 1e-2, rel
    assert max(rel[k] for k in ("engine:torque", "coupling:Fx", "coupling:Fy")) < 1e-3, rel


def test_decoupled_interior_coordinates_equal_the_reduction_coordinates_in_the_train(runs):
    """The rotor shafts' eta' = eta + A s_b (shafts.rotor.DECOUPLE_INTERIOR, the default) against the
    reduction's own eta: an exact change of coordinates, so the results agree to the Newton tolerance:
    the mesh forces to 1e-5 of their RMS, the bearing forces to 1e-3 of their fluctuation (measured
    <= 5e-6 and 1.3e-4 over 40 ms), and the recorded shaft coordinates (mapped back, system.results):
    the modal ones to 1e-4 of their largest value, the seats' (with the spin angles) to 1e-8
    (measured 1.8e-5 and 1.4e-9 over 10 ms)."""
    (_, new), (_, ref) = runs["fast"], runs["coupled"]
    mesh, worst = _mesh_and_bearing_errors(ref, new)
    assert max(mesh.values()) < 1e-5 and worst < 1e-3, (mesh, worst)
    for name in ("input", "intermediate", "output"):
        a, b = ref[f"shaft:{name}:q"], new[f"shaft:{name}:q"]
        nb = 6 * len(runs["fast"][0].shafts[name].seat_nodes)
        eta = np.abs(a[:, nb:]).max()
        assert eta > 1e-7  # the modes are excited
        assert np.abs(a[:, nb:] - b[:, nb:]).max() < 1e-4 * eta, (name, np.abs(a[:, nb:] - b[:, nb:]).max() / eta)
        assert np.abs(a[:, :nb] - b[:, :nb]).max() < 1e-8 * np.abs(a[:, :nb]).max(), name


def test_fast_path_has_no_rigid_bodies(runs):
    """Every ODE2 object of the fast rotor train is an ObjectGenericODE2 with constant matrices
    (no ObjectRigidBody: gears folded, engine constant-mass; the old path has five), so Exudyn
    reuses the mass matrix (docs/performance.md: its massMatrix timer drops to 0)."""
    def rigid_bodies(model):
        mbs = model.mbs
        return sum(mbs.GetObject(i)["objectType"] == "RigidBody" for i in range(mbs.systemData.NumberOfObjects()))

    assert rigid_bodies(runs["fast"][0]) == 0
    assert rigid_bodies(runs["old"][0]) == 5  # four gears and the engine


def test_symbolic_laws_equal_the_parameter_path_in_the_train(runs):
    """LAW_METHOD "symbolic" (mesh k, e, de/dt and the ripple factors as symbolic variables of
    symbolic connector laws) against the per-step parameter writes of the same implicit law
    ("step-implicit"): the same numbers enter the same laws, so mesh and bearing forces agree to the
    Newton tolerance (1e-5 of the fluctuation; measured ~1e-8)."""
    (_, sym), (_, ref) = runs["symbolic"], runs["implicit"]
    for key in ref.signals:
        if key.startswith(("mesh:", "bearing:")) and key.endswith(("force", "Fx", "Fy", "Fz")):
            if np.std(ref[key]) > 1.0:
                assert _rel(ref[key], sym[key]) < 1e-5, key


def test_held_bearing_ripple_equals_the_per_step_ripple_in_the_train(runs):
    """The ripple held over 4 steps at the hold's middle (bearings.base.RippleUpdate) against an update in
    every step: mesh forces within 0.01 % of their RMS, bearing forces within 1 % of their fluctuation
    (measured 0.003 % and 0.27 % over 40 ms; halving h changes the bearing forces by 12 %)."""
    (_, held), (_, ref) = runs["fast"], runs["perstep"]
    mesh, worst = _mesh_and_bearing_errors(ref, held)
    assert max(mesh.values()) < 1e-4, mesh
    assert 0.0 < worst < 1e-2  # the hold does change them, a little


def test_split_mesh_stiffness_equals_the_implicit_law_in_the_train(runs):
    """The default "step" (gears.step_update.SplitMeshStepUpdate: the TVMS's varying part explicit)
    against "step-implicit": mesh forces within 0.1 % of their RMS (the issue's bound; measured 0.014 /
    0.068 % over 40 ms, against 0.9 / 5.7 % for halving h), bearing forces within 1 % of their
    fluctuation, and fewer Newton iterations (measured 1.61 instead of 2.27 per step)."""
    (_, split), (_, ref) = runs["fast"], runs["implicit"]
    mesh, worst = _mesh_and_bearing_errors(ref, split)
    assert max(mesh.values()) < 1e-3 and worst < 1e-2, (mesh, worst)
    assert split.meta["newton"]["iterations_per_step"] < ref.meta["newton"]["iterations_per_step"] - 0.3


@pytest.mark.parametrize("omega", [0.0, 300.0])
def test_folded_gear_equals_the_linearized_rigid_body(omega):
    """A gear folded into a rotor shaft (hub.fold_gear_into_rotor) and the same gear as an
    ObjectRigidBody on the seat's Rxyz node: Exudyn's linearized M, K and D of the two systems
    agree (the folding is the rigid body linearized at the steady spin, gyroscopic term and its
    sign included), for a still and a spinning shaft; the gear adds Omega J_p to the seat's
    tilt damping entries (so the comparison sees the gyroscopic term)."""
    from exudyn_model.gears.hub import gear_inertia

    train = load_train()
    red = reduce_train_shaft(train, "output", with_ffrf=True, with_rotor=True, boundary="full")
    gear = tp.gear_params(train, "G21")
    out = {}
    for fold in (True, False, None):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        body = add_rotor_shaft(mbs, red, (0.0, 0.0, 0.0), omega=omega, stiffness_damping=0.0)
        if fold is not None:
            add_gear(mbs, body, "G21", gear, omega, (0.0, 0.0, 0.0), fold=fold)
        mbs.Assemble()
        out[fold] = [np.asarray(x, float) for x in mbs.ComputeLinearizedSystem()[:3]]
        i = mbs.GetNodeODE2Index(body.seat_nodes["G21"])
    (M1, K1, D1), (M0, K0, D0), (_, _, Dn) = out[True], out[False], out[None]
    np.testing.assert_allclose(M1, M0, rtol=0, atol=1e-9 * np.abs(M0).max())
    np.testing.assert_allclose(K1, K0, rtol=0, atol=1e-9 * np.abs(K0).max())
    np.testing.assert_allclose(D1, D0, rtol=0, atol=1e-9 * max(np.abs(D0).max(), 1.0))
    Jz = gear_inertia(gear)[1]
    assert (D1 - Dn)[i + 3, i + 4] == pytest.approx(omega * Jz, rel=1e-9, abs=1e-12)
    assert (D1 - Dn)[i + 4, i + 3] == pytest.approx(-omega * Jz, rel=1e-9, abs=1e-12)
