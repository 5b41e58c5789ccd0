"""Running-system modes over speed (exudyn_model.system.linear_modes, exudyn_model.system.campbell).

References: (1) the exact simply supported gyroscopic Timoshenko beam
(fem.beam_reference.simply_supported_whirl; Nelson & McVaugh 1976) for the backward and
forward whirl of a uniform rotor shaft in Exudyn at each of several spins (Campbell check
of issue 14: within 0.5 % at each speed); (2) the energy of a spring, k u^2, from the mode
shape and the spring's own law, for the connector energy split; (3) the pinion teeth and
the speed ratio for the mesh orders.
"""
from dataclasses import replace
from functools import partial
from types import SimpleNamespace

import exudyn as exu
from exudyn.itemInterface import MarkerNodePosition, NodePointGround, ObjectConnectorCartesianSpringDamper
import numpy as np
import pytest

from exudyn_model.config.params import load_train
from exudyn_model.shafts.rotor import add_rotor_shaft, rotor_precompute
from exudyn_model.system.build import build_train
from exudyn_model.system.campbell import CAMPBELL_SWITCHES, excitation_orders, mac_matrix, track_modes
from exudyn_model.system.linear_modes import linear_modes, running_state
from exudyn_model.system.options import ModelOptions
from fem.beam_reference import simply_supported_whirl
from fem.geometry import STEEL, Seat, Segment, ShaftGeometry
from fem.pipeline import ReductionSettings, reduce_shaft

D_SHAFT, L_SHAFT, W_SEAT = 0.1, 1.0, 0.025


@pytest.fixture(scope="module")
def uniform_shaft():
    geom = ShaftGeometry("ss", (Segment(L_SHAFT, D_SHAFT),), (Seat("A", "bearing", W_SEAT / 2, W_SEAT),
                                                             Seat("B", "bearing", L_SHAFT - W_SEAT / 2, W_SEAT)))
    return reduce_shaft(geom, ReductionSettings(boundary="full", n_eigenmodes=8, element_length=0.05,
                                                n_circumferential=8),
                        extra={"rotor": partial(rotor_precompute, density=STEEL.density)}, use_cache=False)


def _rotor_on_supports(red, spin):
    """The uniform shaft as a rotor at `spin` [rad/s] on stiff isotropic supports at both seats
    (as tests/shafts/test_rotor_body.py), wrapped as a model for linear_modes."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    body = add_rotor_shaft(mbs, red, (0.0, 0.0, 0.0), omega=spin, stiffness_damping=0.0)
    bearings = {}
    for s, kz in (("A", 1e9), ("B", 0.0)):
        p = body.seat_positions[s]
        g = mbs.AddMarker(MarkerNodePosition(nodeNumber=mbs.AddNode(NodePointGround(referenceCoordinates=list(p)))))
        obj = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
            markerNumbers=[g, body.seat_position_markers[s]], stiffness=[1e12, 1e12, kz]))
        bearings[s] = SimpleNamespace(kind="cartesian", objects=[obj])
    mbs.Assemble()
    return SimpleNamespace(mbs=mbs, SC=SC, shafts={"ss": body}, bearings=bearings), body


def test_whirl_modes_follow_the_timoshenko_beam_at_every_speed(uniform_shaft):
    """Campbell check: at 1500-6000 rad/s the first backward and forward whirl of the running
    rotor (linear_modes, gyroscopic) match the exact beam of the span within 0.5 % at each
    speed, and MAC tracking keeps backward and forward whirl apart as they split. The split
    carries the overhang correction 1 + 2 w / (L - w) of tests/shafts/test_rotor_body.py (1 %)."""
    spins = [1500.0, 3000.0, 4500.0, 6000.0]
    shapes, first = [], []
    for spin in spins:
        model, body = _rotor_on_supports(uniform_shaft, spin)
        lm = linear_modes(model, gyroscopic=True)
        bw, fw = (w / (2 * np.pi) for w in simply_supported_whirl(L_SHAFT - W_SEAT, STEEL, spin, D_SHAFT))
        sel = np.flatnonzero(lm.frequencies > 0.3 * bw)[:2]
        got = lm.frequencies[sel]
        assert got[0] == pytest.approx(bw, rel=5e-3) and got[1] == pytest.approx(fw, rel=5e-3), (spin, got, bw, fw)
        split = (fw - bw) * (1 + 2 * W_SEAT / (L_SHAFT - W_SEAT))
        assert got[1] - got[0] == pytest.approx(split, rel=0.01)
        # the supports are 1e12 N/m: the shaft stores the strain energy; lateral motion of the seats
        # (the rest of the kinetic energy is in the modal coordinates, kind "other"), no torsion
        assert lm.labels[sel[0]] == lm.labels[sel[1]] == "bending ss"
        assert np.all(lm.kinetic["lateral"][sel] > 0.5) and np.all(lm.kinetic["torsion"][sel] < 1e-3)
        for part in ("bearing:A", "bearing:B"):
            assert np.all(lm.energy[part][sel] < 0.01)
        shapes.append(lm.shapes[:, sel])
        first.append(got)
    index, mac = track_modes(shapes)
    assert np.all(index == [0, 1]) and np.all(mac > 0.9)
    # backward and forward whirl are orthogonal in the MAC sense (circular, opposite senses)
    assert mac_matrix(shapes[-1][:, :1], shapes[-1][:, 1:])[0, 0] < 0.1


def test_track_modes_follows_shapes_through_a_frequency_crossing():
    """Two modes whose frequencies cross between the sets keep their identity (the
    shapes, not the frequency order, decide): set 2 lists them swapped."""
    rng = np.random.default_rng(1)
    a, b, c = (rng.standard_normal(20) for _ in range(3))
    s1 = np.column_stack([a, b, c])
    s2 = np.column_stack([b + 0.05 * c, a, c])  # ascending order at speed 2: b below a
    index, mac = track_modes([s1, s2])
    assert index[1].tolist() == [1, 0, 2]
    assert mac[1, 2] == pytest.approx(1.0) and mac[1, 0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="n_modes"):
        track_modes([s1, s2], n_modes=4)


@pytest.fixture(scope="module")
def mean_train_modes():
    train = load_train()
    model = build_train(train, replace(ModelOptions(), **CAMPBELL_SWITCHES))
    return model, linear_modes(model, gyroscopic=True)


def test_energy_split_of_the_train_matches_each_springs_own_law(mean_train_modes):
    """The strain-energy share the split gives each mesh (its connector switched off) equals
    k0 |delta|^2 from the aux line-of-action coordinates (mean mesh stiffness: tvms off), and
    each bearing's equals sum_c k_c |u_c|^2 of its seat displacement with the law's kxx, kyy,
    kzz (no ripple), to 1e-6 of the mode's energy, for every mode below 2.5 kHz."""
    model, lm = mean_train_modes
    low = lm.frequencies < 2500.0
    for pair in model.meshes:
        np.testing.assert_allclose(lm.energy[f"mesh:{pair}"][low], lm.mesh_energy[pair][low], atol=1e-6)
    mbs, Q = model.mbs, lm.shapes
    total = np.real(np.einsum("ij,ij->j", Q.conj(), _sym_k(model) @ Q))
    for name, brg in model.bearings.items():
        bp = model.train.bearing(name)
        i0 = mbs.GetNodeODE2Index(model.shafts[bp.shaft].seat_nodes[bp.seat])
        law = brg.law
        e = sum(k * np.abs(Q[i0 + c]) ** 2 for c, k in enumerate((law.kxx, law.kyy, law.kzz))) / total
        np.testing.assert_allclose(lm.energy[f"bearing:{name}"][low], e[low], atol=1e-6)
    total_share = sum(lm.energy.values())
    np.testing.assert_allclose(total_share, 1.0, atol=1e-9)
    assert np.all(np.abs(lm.energy["other"]) < 1e-6)  # the rest is block-diagonal over the shafts


def _sym_k(model):
    """The symmetric stiffness of the running train (spin lock off, drive flanks linear)."""
    with running_state(model) as mbs:
        K = np.asarray(mbs.ComputeLinearizedSystem()[1], float)
    return 0.5 * (K + K.T)


def test_train_labels_name_the_drive_line_and_the_mesh_modes(mean_train_modes):
    """The lowest mode is the drive-line mode (engine against train over the coupling,
    tests/engine/test_engine_inertia.py): labelled "torsion coupling", its kinetic energy in
    spin coordinates; each pair's coupled mesh mode carries the mesh or a torsion label."""
    model, lm = mean_train_modes
    assert lm.labels[0] == "torsion coupling" and lm.kinetic["torsion"][0] > 0.99
    for pair in model.meshes:
        f, _ = lm.mesh_mode(pair)
        j = int(np.argmin(np.abs(lm.frequencies - f)))
        assert lm.labels[j].split()[0] in ("mesh", "torsion"), lm.labels[j]
    # the conservative gyroscopic system: lambda = +-i w. The general eigen-solver leaves a round-off
    # real part of up to 1.3e-8 of |lambda| with the gears folded into the rotors (7e-9 with the gears as
    # rigid bodies, measured 2026-12-18); the train's own damping, which a wrong split of D would let
    # in, gives at least 4e-3 below 2.5 kHz (the damped test below): the bound lies between the two
    assert np.all(np.abs(lm.damping_ratio) < 1e-6)


def test_damped_running_modes_decay(mean_train_modes):
    """With the train's damping (mesh, bearings, shafts' beta K) every mode below 2.5 kHz
    decays (zeta > 0: the running train is stable), and the lightly damped drive-line mode
    keeps its frequency (damped frequency w sqrt(1 - zeta^2), to 1 %)."""
    model, lm = mean_train_modes
    dm = linear_modes(model, gyroscopic=True, damped=True)
    low = dm.frequencies < 2500.0
    assert np.all(dm.damping_ratio[low] > 0)
    assert dm.frequencies[0] == pytest.approx(lm.frequencies[0], rel=0.01)


def test_excitation_orders_of_the_paper_train():
    """Mesh orders per engine revolution: z_33 = 33 on the input shaft, and z_37 times the
    speed ratio 33 / 26 of pair 1 for pair 2; the engine orders 4, 8, ..."""
    orders = excitation_orders(load_train())
    assert orders["mesh pair1"] == pytest.approx(33.0, rel=1e-12)
    assert orders["mesh pair2"] == pytest.approx(37 * 33 / 26, rel=1e-12)
    assert orders["engine 4"] == 4.0 and orders["engine 24"] == 24.0


def test_damped_needs_gyroscopic(mean_train_modes):
    model, _ = mean_train_modes
    with pytest.raises(ValueError, match="gyroscopic"):
        linear_modes(model, damped=True)
