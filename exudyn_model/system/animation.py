"""A ParaView animation of the running train: a ``.pvd`` time series of VTU frames.

``add_animation_sensors(model)`` (before the run) adds the sensors an animation needs, recorded
as 2-D signals ``shaft:<name>:q`` (a shaft's coordinates, exudyn_model.system.animation_shapes);
the gears sit on their seats (ideal hubs) and are placed by their seat's pose. Without it a run
has none of them. ``write_animation(model, results, out_dir, spec)`` (after the run) writes, for every frame
of ``spec`` (window [t0, t1] [s] of simulated time, ``fps`` frames per simulated second, each
at the recorded sample nearest to its time):

* ``frames/shaft_<name>_<part>_<k>.vtu``: the shaft's FE mesh turned by its spin, its points moved by
  ``scale`` x the displacement, with the point vector ``displacement`` [m] (unscaled);
* ``frames/gears_<k>.vtu``: every gear as an annulus turned by its angle (cell data ``tooth``,
  ``gear``: its index in ``gears`` of the .pvd's metadata);
* ``frames/bearings_<k>.vtu``: one vertex per bearing at its seat ring's centre, point vector
  ``force`` [N] (the run's ``bearing:<name>:F*`` signals, same sign) and ``force_magnitude``;
* ``train.pvd``: the collection, one DataSet per part and frame with its time [s].

docs/paraview.md says how to open it (Warp By Vector, Glyph).
"""
from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import re
from xml.etree import ElementTree
from xml.sax.saxutils import quoteattr

import exudyn as exu
from exudyn.itemInterface import SensorNode
import numpy as np

from exudyn_model.system.animation_shapes import gear_frame, gear_shape, seat_pose, shaft_frame, shaft_shape

DEFAULT_FPS = 2000.0  # frames per simulated second
DEFAULT_LENGTH = 0.02  # [s] default window: the last 20 ms of the run


@dataclass(frozen=True)
class AnimationSpec:
    """window: (t0, t1) [s] of simulated time, or None for the last ``DEFAULT_LENGTH`` of the run;
    fps: frames per simulated second (> 0); scale: factor on the displacements and tilts in the
    frames' point positions (>= 0; 1: true size, 0: rigid spinning train)."""

    window: tuple | None = None
    fps: float = DEFAULT_FPS
    scale: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.fps, bool) or not (isinstance(self.fps, (int, float)) and math.isfinite(self.fps)
                                              and self.fps > 0):
            raise ValueError("animation fps (--animate-fps) must be a finite number > 0 (frames per "
                             f"simulated second), got {self.fps!r}")
        if isinstance(self.scale, bool) or not (isinstance(self.scale, (int, float)) and math.isfinite(self.scale)
                                                and self.scale >= 0):
            raise ValueError(f"animation scale (--animate-scale) must be a finite number >= 0, got {self.scale!r}")
        if self.window is not None:
            w = tuple(self.window)
            if len(w) != 2 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in w) \
                    or not 0 <= w[0] < w[1]:
                raise ValueError(f"animation window (--animate-window) must be two times 0 <= T0 < T1 [s], "
                                 f"got {self.window!r}")
            object.__setattr__(self, "window", (float(w[0]), float(w[1])))

    def check_run(self, t_end: float, output_step: float) -> None:
        """ValueError unless the window lies in [0, t_end] and fps is at most the sample rate 1/output_step."""
        if self.window is not None and self.window[1] > t_end * (1 + 1e-12):
            raise ValueError(f"animation window (--animate-window) {self.window} s must end by the run's end, "
                             f"t_end = {t_end:g} s")
        if self.fps > (1 + 1e-9) / output_step:
            raise ValueError(f"animation fps (--animate-fps) {self.fps:g} exceeds the sample rate of the run, "
                             f"{1 / output_step:g} samples per simulated second")

    def frame_indices(self, t: np.ndarray) -> np.ndarray:
        """Sample indices of the frames in the recorded times t [s] (nearest sample, no repeats)."""
        t = np.asarray(t, float)
        if len(t) == 0:
            raise ValueError("the run recorded no samples to animate")
        t0, t1 = self.window if self.window is not None else (max(t[0], t[-1] - DEFAULT_LENGTH), t[-1])
        if t0 > t[-1] or t1 < t[0]:
            raise ValueError(f"animation window ({t0:g}, {t1:g}) s lies outside the recorded run "
                             f"[{t[0]:g}, {t[-1]:g}] s")
        times = t0 + np.arange(int(math.floor((t1 - t0) * self.fps + 1e-9)) + 1) / self.fps
        times = times[(times >= t[0] - 1e-12) & (times <= t[-1] + 1e-12)]
        idx = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
        idx = np.where(np.abs(t[idx - 1] - times) <= np.abs(t[idx] - times), idx - 1, idx)
        return np.unique(idx)


def _node_sensor(mbs, node, output) -> int:
    return mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=output, storeInternal=True))


def add_animation_sensors(model) -> None:
    """Add the sensors of ``shaft:<name>:q`` to `model` (before the run); each entry of
    model.sensors is a list of sensors whose columns make up one 2-D signal."""
    mbs, OV = model.mbs, exu.OutputVariableType
    for name, body in model.shafts.items():
        if body.kind == "rotor":
            seats = model.reductions[name].model.interface_names
            sensors = [_node_sensor(mbs, body.seat_nodes[s], OV.Coordinates) for s in seats]
            if body.modal_node is not None:
                sensors.append(_node_sensor(mbs, body.modal_node, OV.Coordinates))
        else:
            sensors = [_node_sensor(mbs, body.frame_node, OV.Position),
                       _node_sensor(mbs, body.frame_node, OV.RotationMatrix)]
            if body.kind == "ffrf":
                sensors.append(_node_sensor(mbs, body.modal_node, OV.Coordinates))
        model.sensors[f"shaft:{name}:q"] = sensors


def _shapes(model):
    shafts = {}
    for sp in model.train.shafts:
        body = model.shafts[sp.name]
        origin = (sp.center_xy[0], sp.center_xy[1], sp.z_offset)
        shafts[sp.name] = shaft_shape(sp.name, body.kind, model.reductions[sp.name], origin, body.mode_basis)
    gears = {}
    for g in model.train.gears:
        p = model.gears[g.name].params
        center = model.shafts[g.shaft].seat_positions[g.seat]
        gears[g.name] = (g.shaft, g.seat, gear_shape(g.name, p.n_teeth, p.hub_bore_radius, p.reference_radius,
                                                     p.face_width, center))
    return shafts, gears


def _signal(results, key):
    try:
        return results[key]
    except KeyError:
        raise ValueError(f"the run has no signal {key!r}: call system.animation.add_animation_sensors(model) "
                         "before the run") from None


def write_animation(model, results, out_dir, spec: AnimationSpec = AnimationSpec()) -> Path:
    """Write the animation of `results` (a run of `model` with ``add_animation_sensors``) into
    `out_dir` (module docstring); returns the path of ``train.pvd``."""
    import meshio  # deferred: 0.25 s, only when an animation is written (keeps the commands' --help fast)

    out = Path(out_dir)
    frames_dir = out / "frames"
    frames_dir.mkdir(parents=True, exist_ok=True)
    for old in frames_dir.glob("*.vtu"):
        old.unlink()
    shafts, gears = _shapes(model)
    q_shaft = {n: _signal(results, f"shaft:{n}:q") for n in shafts}
    forces = {b: np.column_stack([_signal(results, f"bearing:{b}:F{c}") for c in "xyz"]) for b in model.bearings}
    gear_list = [g for _, _, g in gears.values()]
    offsets = np.cumsum([0] + [len(g.points) for g in gear_list])
    gear_cells = np.vstack([g.cells + offsets[i] for i, g in enumerate(gear_list)])
    gear_tooth = np.concatenate([g.tooth for g in gear_list])
    gear_index = np.concatenate([np.full(len(g.cells), float(i)) for i, g in enumerate(gear_list)])
    bearing_names = list(model.bearings)
    entries = []
    for k, i in enumerate(spec.frame_indices(results.t)):
        t = float(results.t[i])
        ring_centres = {}
        for part, (name, shape) in enumerate(shafts.items()):
            ref, disp = shaft_frame(shape, q_shaft[name][i])
            points = ref + spec.scale * disp
            for seat, ring in shape.rings.items():
                ring_centres[(name, seat)] = points[ring].mean(axis=0)
            f = frames_dir / f"shaft_{re.sub(r'[^A-Za-z0-9_-]', '_', name)}_{part}_{k:05d}.vtu"
            meshio.write(f, meshio.Mesh(points, [(shape.cell_type, shape.cells)], point_data={"displacement": disp}))
            entries.append((t, part, f"shaft:{name}", f))
        pts = np.vstack([gear_frame(g, seat_pose(shafts[shaft], q_shaft[shaft][i], seat), spec.scale)
                         for shaft, seat, g in gears.values()])
        f = frames_dir / f"gears_{k:05d}.vtu"
        meshio.write(f, meshio.Mesh(pts, [("hexahedron", gear_cells)],
                                    cell_data={"tooth": [gear_tooth], "gear": [gear_index]}))
        entries.append((t, len(shafts), "gears", f))
        if bearing_names:
            bp = np.array([ring_centres[(model.train.bearing(b).shaft, model.train.bearing(b).seat)]
                           for b in bearing_names])
            F = np.array([forces[b][i] for b in bearing_names])
            f = frames_dir / f"bearings_{k:05d}.vtu"
            meshio.write(f, meshio.Mesh(bp, [("vertex", np.arange(len(bp))[:, None])],
                                        point_data={"force": F, "force_magnitude": np.linalg.norm(F, axis=1)}))
            entries.append((t, len(shafts) + 1, "bearings", f))
    pvd = out / "train.pvd"
    write_pvd(pvd, entries, comment=f"gears: {list(gears)}; bearings: {bearing_names}")
    return pvd


def write_pvd(path, entries, comment: str = "") -> Path:
    """A ParaView collection file: entries (time [s], part index, part name, VTU path)."""
    path = Path(path)
    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">']
    if comment:
        lines.append(f"<!-- {comment.replace('--', '- -')} -->")
    lines.append("  <Collection>")
    for t, part, name, f in entries:
        rel = Path(f).resolve().relative_to(path.parent.resolve()).as_posix()
        lines.append(f'    <DataSet timestep="{t!r}" group="" part="{part}" name={quoteattr(name)} '
                     f'file={quoteattr(rel)}/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines))
    return path


def read_pvd(path) -> list[dict]:
    """The DataSets of a .pvd file: dicts with timestep (float), part (int), name and file (Path)."""
    path = Path(path)
    out = []
    for d in ElementTree.parse(path).getroot().iter("DataSet"):
        out.append({"timestep": float(d.get("timestep")), "part": int(d.get("part")), "name": d.get("name", ""),
                    "file": path.parent / d.get("file")})
    return out
