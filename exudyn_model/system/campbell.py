"""Whole-train Campbell data: the linearized running train at each engine speed, modes tracked.

At each engine speed n [r/min] the train is built with ``engine.speed_rpm = n`` (every shaft
spins at its steady speed, the rotor shafts carry the gyroscopic matrix of that spin,
exudyn_model.shafts.rotor) and linearized as it runs (exudyn_model.system.linear_modes with
``gyroscopic=True``: spin lock released, drive flanks in contact, the gyroscopic matrices of
the shafts and gears), so the whirl modes split into backward and forward whirl with speed.
The linearization uses the time-mean system: the mean mesh stiffness k0 (``tvms=False``)
and the bearings without their ball-pass ripple (``bearing_ripple=False``,
``CAMPBELL_SWITCHES``); every other option is the sweep's.

Modes are followed from speed to speed by their shapes: the modal assurance criterion
MAC_ij = |q_i^H q_j|^2 / (|q_i|^2 |q_j|^2) of the shapes at consecutive speeds (the same
coordinates: the same train), assigned one to one to maximise the total MAC (Hungarian
method, scipy.optimize.linear_sum_assignment; Allemang, Sound Vib. 37 (2003) 14). Column j
of :attr:`Campbell.frequencies` is one mode across the speeds.

The excitation orders, per engine revolution: the engine orders (``ENGINE_ORDERS``, the
firing order 4 of the four-stroke V8 and its multiples) and each pair's mesh order
z_pinion |Omega_pinion| / Omega_engine; a line of order k is f = k n / 60.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from scipy.optimize import linear_sum_assignment

from exudyn_model.config import parts as tp
from exudyn_model.config.operating_point import operating_point
from exudyn_model.config.params import TrainParams, load_train
from exudyn_model.system.build import build_train
from exudyn_model.system.linear_modes import LinearModes, linear_modes
from exudyn_model.system.options import ModelOptions

ENGINE_ORDERS = (4, 8, 12, 16, 20, 24)
CAMPBELL_SWITCHES = {"tvms": False, "bearing_ripple": False}
SPEED_KEY = "engine.speed_rpm"


@dataclass(frozen=True)
class Campbell:
    """speeds_rpm (n_s,) engine speeds [r/min]; frequencies (n_s, n_m) [Hz], column j = one
    tracked mode; damping_ratio (n_s, n_m) (zeros unless damped); labels (n_s, n_m) the mode
    labels (linear_modes) at each speed; mac (n_s, n_m) MAC of each mode with its match at the
    previous speed (1 at the first); orders {name: order per engine revolution}."""

    speeds_rpm: np.ndarray
    frequencies: np.ndarray
    damping_ratio: np.ndarray
    labels: np.ndarray
    mac: np.ndarray
    orders: dict

    def track_label(self, j: int) -> str:
        """The label mode j carries at most speeds."""
        names, counts = np.unique(self.labels[:, j], return_counts=True)
        return str(names[int(np.argmax(counts))])


def excitation_orders(train: TrainParams, engine_orders=ENGINE_ORDERS) -> dict[str, float]:
    """{name: order}: "engine <k>" for each engine order k, "mesh <pair>" for each gear pair's
    mesh order z_pinion |Omega_pinion| / Omega_engine (steady speeds, config.operating_point)."""
    op = operating_point(train)
    out = {f"engine {k:g}": float(k) for k in engine_orders}
    for spec in train.gear_pairs:
        z = tp.gear_params(train, spec.pinion).n_teeth
        w = abs(op.shaft_speeds[train.gear(spec.pinion).shaft])
        out[f"mesh {spec.name}"] = z * w / abs(op.engine_speed)
    return out


def mac_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """MAC between the columns of A (n, a) and B (n, b): |a^H b|^2 / (|a|^2 |b|^2), (a, b)."""
    A, B = np.asarray(A), np.asarray(B)
    num = np.abs(A.conj().T @ B) ** 2
    return num / np.outer(np.sum(np.abs(A) ** 2, axis=0), np.sum(np.abs(B) ** 2, axis=0))


def track_modes(shapes: list, n_modes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Follow modes across a sequence of shape sets (each (n, m_s), columns by ascending
    frequency): (index (n_s, n_modes) column of each tracked mode in each set, mac (n_s, n_modes)).
    Tracked mode j starts as column j of the first set; n_modes defaults to the smallest m_s."""
    n = min(S.shape[1] for S in shapes) if n_modes is None else int(n_modes)
    if n < 1 or any(S.shape[1] < n for S in shapes):
        raise ValueError(f"n_modes must be in [1, {min(S.shape[1] for S in shapes)}], got {n}")
    index = np.zeros((len(shapes), n), int)
    mac = np.ones((len(shapes), n))
    index[0] = np.arange(n)
    for s in range(1, len(shapes)):
        prev = shapes[s - 1][:, index[s - 1]]
        M = mac_matrix(prev, shapes[s])
        rows, cols = linear_sum_assignment(-M)
        index[s, rows] = cols
        mac[s, rows] = M[rows, cols]
    return index, mac


def train_at_speed(config: str | None, speed_rpm: float, overrides=None) -> TrainParams:
    """The train file (None: the embedded paper train) at engine speed `speed_rpm` [r/min]."""
    return load_train(config, {**(overrides or {}), SPEED_KEY: float(speed_rpm)})


def modes_at_speed(config: str | None, speed_rpm: float, options: ModelOptions = ModelOptions(),
                   overrides=None, f_min: float = 1.0, damped: bool = False) -> LinearModes:
    """The running train's gyroscopic modes at one engine speed (module docstring);
    a module-level function, so it can run in a worker process."""
    train = train_at_speed(config, speed_rpm, overrides)
    model = build_train(train, replace(options, **CAMPBELL_SWITCHES))
    return linear_modes(model, f_min=f_min, gyroscopic=True, damped=damped)


def campbell(config: str | None, speeds_rpm, options: ModelOptions = ModelOptions(), overrides=None,
             f_max: float | None = None, damped: bool = False, engine_orders=ENGINE_ORDERS,
             say: Callable[[str], None] = lambda msg: None, map_=map) -> Campbell:
    """Campbell data of the train over `speeds_rpm` (ascending, [r/min]; module docstring);
    f_max [Hz]: keep the tracked modes that lie below it at some speed (None: all).
    map_: a map over the speeds after the first (e.g. an Executor's ``map``; default: in this process)."""
    speeds = np.asarray(speeds_rpm, float)
    if speeds.ndim != 1 or len(speeds) < 2 or np.any(np.diff(speeds) <= 0):
        raise ValueError(f"speeds_rpm must be at least two ascending speeds, got {speeds_rpm!r}")
    n = len(speeds)
    # the first speed here: it fills the shaft-reduction cache before the others fan out
    modes = [modes_at_speed(config, speeds[0], options, overrides, 1.0, damped)]
    modes += list(map_(modes_at_speed, [config] * (n - 1), list(speeds[1:]), [options] * (n - 1),
                       [overrides] * (n - 1), [1.0] * (n - 1), [damped] * (n - 1)))
    say(f"campbell: {n} speeds, {min(len(m.frequencies) for m in modes)} modes each")
    index, mac = track_modes([m.shapes for m in modes])
    F = np.array([m.frequencies[i] for m, i in zip(modes, index)])
    Z = np.array([m.damping_ratio[i] for m, i in zip(modes, index)])
    L = np.array([np.asarray(m.labels, dtype=object)[i] for m, i in zip(modes, index)], dtype=object)
    keep = np.ones(F.shape[1], bool) if f_max is None else np.any(F <= f_max, axis=0)
    order = np.argsort(F[0, keep], kind="stable")
    cols = np.flatnonzero(keep)[order]
    orders = excitation_orders(train_at_speed(config, speeds[0], overrides), engine_orders)
    return Campbell(speeds, F[:, cols], Z[:, cols], L[:, cols], mac[:, cols], orders)
