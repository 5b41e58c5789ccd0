"""Every key a train file may hold: its kind, unit, range and why (docs/configuration.md).

A section is a mapping field name -> :class:`Key`; the TOML key is the field name plus a
unit suffix of the key's quantity (``face_width_mm``, ``face_width_m``; units.DIMENSIONS),
or the bare field name for dimensionless keys (which may also take ``_percent``). Ranges are
inclusive and given in the key's display unit. A *plausible* range catches unit slips and
typing errors (``face_width_m = 50``); ``allow_implausible = true`` at the top of a file
accepts values outside it (the physics' own validity checks still apply). A *hard* range
(FE resolution, accuracy grade) bounds what the model can compute: nothing lifts it.
``exudyn_model.config.validation`` checks a parsed file against these tables.
"""
from __future__ import annotations

from dataclasses import dataclass

from exudyn_model.physics.ball_bearing import PRESSURE_CENTRES
from exudyn_model.physics.engine import NUMBERINGS
from exudyn_model.physics.gear_geometry import ACCURACY_GRADES
from fem.crankshaft import N_THROWS
from fem.geometry import SEAT_KINDS
from fem.settings import BOUNDARIES, ELEMENT_TYPES, INTERFACES

KINDS = ("number", "int", "bool", "str", "choice", "name", "numbers", "ints", "names", "table", "tables",
         "named_tables")


@dataclass(frozen=True)
class Key:
    """kind (KINDS); unit: display unit of the range, which sets the key's quantity (None:
    dimensionless); lo, hi: inclusive range in `unit`; hard: a range allow_implausible does
    not lift; required; choices (kind "choice"); count (min, max): entries of an array or
    table list, characters of a string; table: the section of a table kind; defaults: the
    top-level table whose keys count as given for each entry (gear_defaults for gears);
    partial: a table of defaults (its table's required keys may be missing); why: the
    range's source, for the docs."""

    kind: str
    unit: str | None = None
    lo: float | None = None
    hi: float | None = None
    hard: bool = False
    required: bool = False
    choices: tuple = ()
    count: tuple[int, int] | None = None
    table: str | None = None
    defaults: str | None = None
    partial: bool = False
    why: str = ""


def num(unit, lo, hi, why="", **kw) -> Key:
    return Key("number", unit, lo, hi, why=why, **kw)


def integer(lo, hi, why="", **kw) -> Key:
    return Key("int", None, lo, hi, why=why, **kw)


def flag(why="") -> Key:
    return Key("bool", why=why)


def choice(options, why="", **kw) -> Key:
    return Key("choice", choices=tuple(options), why=why, **kw)


def name(why="", **kw) -> Key:
    return Key("name", why=why, **kw)


# ISO 1328-1 defines tolerances for grades 0..12 (1995) and 1..11 (2013); the model uses both
GRADE_WHY = "ISO 1328-1:2013 f_pt (excitation figures) is defined for 1..11; the 1995 f_i' of the model for 0..12"
METAL_E = "metals: magnesium 45 GPa .. tungsten 411 GPa (Ashby, Materials Selection in Mechanical Design, 2011)"
METAL_NU = "metals: 0.21 (grey cast iron) .. 0.44 (lead)"

MATERIAL = {
    "youngs_modulus": num("GPa", 40.0, 450.0, METAL_E, required=True),
    "poisson_ratio": num(None, 0.2, 0.45, METAL_NU, required=True),
    "density": num("kg_per_m3", 1500.0, 20000.0, "magnesium 1740 .. tungsten 19300 kg/m^3", required=True),
}

FE = {
    "element_type": choice(ELEMENT_TYPES),
    "n_circumferential": integer(8, 64, "a multiple of 4; 8: the mesher's minimum; 64: 5 x the default 12 (24 changes "
                                 "the frequencies < 0.01 %, docs/fem.md)", hard=True),
    "element_length": num("mm", 2.0, 200.0, "2 mm: 1/12 of the default 25 mm (halving that changes < 0.4 %)", hard=True),
    "n_eigenmodes": integer(1, 200, "15 keep every mode to 5 kHz within 1 % (docs/modal_report.md)", hard=True),
    "interface": choice(INTERFACES),
    "boundary": choice(BOUNDARIES),
}

SEGMENT = {
    "length": num("mm", 1.0, 3000.0, "1 mm .. 3 m", required=True),
    "outer_diameter": num("mm", 5.0, 1000.0, "vehicle and industrial gearbox shafts: 5 mm .. 1 m", required=True),
    "inner_diameter": num("mm", 0.0, 990.0, "0: solid; below the outer diameter (geometry check)"),
}

SEAT = {
    "name": name(required=True),
    "kind": choice(SEAT_KINDS, required=True),
    "z_center": num("mm", 0.0, 10000.0, "on the shaft (geometry check)", required=True),
    "width": num("mm", 1.0, 1000.0, "1 mm .. 1 m", required=True),
}

SHAFT = {
    "name": name(required=True),
    "material": name("a [materials] entry"),
    "center_xy": Key("numbers", "mm", -10000.0, 10000.0, count=(2, 2), why="within a 20 m housing"),
    "z_offset": num("mm", -10000.0, 10000.0, "within a 20 m housing"),
    "segments": Key("tables", table="segment", count=(1, 200), required=True),
    "seats": Key("tables", table="seat", count=(1, 100), required=True),
}

GEAR = {
    "name": name(required=True),
    "shaft": name(required=True),
    "seat": name(required=True),
    "material": name("a [materials] entry"),
    "n_teeth": integer(8, 300, "spur gears of power trains; the geometry checks undercut and pointed teeth",
                       required=True),
    "module": num("mm", 0.5, 50.0, "ISO 54:1996 (series 1: 1 .. 50 mm) and fine modules from 0.5 mm", required=True),
    "pressure_angle": num("deg", 14.5, 30.0, "14.5 (old AGMA) .. 20 (ISO 53) .. 25-30 (heavy duty)", required=True),
    "profile_shift": num(None, -1.0, 1.5, "DIN 3992; the geometry checks undercut and pointed teeth", required=True),
    "face_width": num("mm", 3.0, 500.0, "3 mm .. 0.5 m", required=True),
    "hub_bore_radius": num("mm", 2.0, 1000.0, "below the root radius (geometry check)", required=True),
    "addendum_coefficient": num(None, 0.5, 1.5, "ISO 53: 1.0; stub 0.8; long addendum 1.25"),
    "dedendum_coefficient": num(None, 0.8, 2.0, "ISO 53 profiles A-D: 1.25-1.4"),
    "tool_tip_radius_coefficient": num(None, 0.0, 0.5, "ISO 53 profiles A-D: 0.25-0.39"),
    "accuracy_grade": integer(*ACCURACY_GRADES, GRADE_WHY, hard=True),
}

GEAR_PAIR = {
    "name": name("default pair<i>"),
    "pinion": name(required=True),
    "gear": name(required=True),
    "centre_distance": num("mm", 10.0, 5000.0, "from the shaft layout if omitted"),
    "damping_ratio": num(None, 0.0, 0.2, "Kasuba & Evans (1981): 0.03-0.17"),
    "tip_shortening": flag(),
    "tooth_thickness_codes": Key("str", count=(2, 2), why="GB 10095-88 codes, e.g. \"GJ\""),
    "normal_backlash": num("mm", 0.0, 2.0, "ISO/TR 10064-2 j_bn,min for a = 1 m, m = 25 mm: 0.88 mm; 7GJ here: 0.25 mm"),
}

BEARING = {
    "name": name(required=True),
    "shaft": name(required=True),
    "seat": name(required=True),
    "material": name("a [materials] entry: E and nu of balls and rings"),
    "locating": flag("takes the shaft's axial load"),
    "pressure_centre": choice(PRESSURE_CENTRES),
    "pitch_diameter": num("mm", 10.0, 2000.0, "ISO 15 angular-contact series", required=True),
    "ball_diameter": num("mm", 1.0, 200.0, "below the pitch diameter (bearing check)", required=True),
    "contact_angle": num("deg", 0.0, 45.0, "deep groove 0; angular contact 15-40 (ISO 15 72xx B: 40)",
                         required=True),
    "conformity": num(None, 0.505, 0.6, "groove radius / ball diameter 0.515-0.54 (Harris, Rolling Bearing "
                      "Analysis)", required=True),
    "inner_conformity": num(None, 0.505, 0.6, "as conformity"),
    "outer_conformity": num(None, 0.505, 0.6, "as conformity"),
    "youngs_modulus": num("GPa", 40.0, 450.0, METAL_E),
    "poisson_ratio": num(None, 0.2, 0.45, METAL_NU),
    "oil_density": num("kg_per_m3", 700.0, 1100.0, "mineral and synthetic oils 800-1000 kg/m^3"),
    "oil_kinematic_viscosity": num("mm2_per_s", 1.0, 3500.0, "ISO 3448 grades VG 2 .. VG 3200"),
    "pressure_viscosity_coefficient": num("per_GPa", 5.0, 50.0, "mineral and synthetic oils 8-35 1/GPa "
                                          "(Hamrock & Dowson 1981)"),
    "n_balls": integer(3, 100),
    "radial_clearance": num("um", 0.0, 300.0, "ISO 5753-1: up to group C5 of large bearings"),
    "width": num("mm", 3.0, 500.0),
}

ENGINE = {
    "n_cylinders": integer(2, 24, "even (two cylinders per crankpin)"),
    "bank_angle": num("deg", 15.0, 180.0, "narrow V 15 .. boxer 180"),
    "bore": num("mm", 30.0, 400.0, "vehicle diesels 80-180 mm"),
    "stroke": num("mm", 30.0, 500.0, "vehicle diesels 80-200 mm"),
    "rod_length": num("mm", 50.0, 1200.0, "above stroke/2 (engine check)"),
    "crank_throw_angles": Key("numbers", "deg", -360.0, 360.0, count=(1, 12)),
    "firing_order": Key("ints", None, 1, 24, count=(2, 24), why="a permutation of the cylinders (engine check)"),
    "cylinder_numbering": choice(NUMBERINGS),
    "reciprocating_mass": num("kg", 0.05, 200.0, "per cylinder"),
    "rotating_mass": num("kg", 0.0, 200.0, "per cylinder"),
    "compression_ratio": num(None, 6.0, 25.0, "spark ignition 8-12, diesel 14-23"),
    "imep": num("MPa", 0.2, 4.0, "heavy diesels at full load up to 3 MPa"),
    "peak_pressure": num("MPa", 2.0, 30.0, "current heavy diesels up to 25 MPa"),
    "crankcase_pressure": num("MPa", 0.0, 0.5, "absolute, about 0.1 MPa"),
    "speed": num("rpm", 300.0, 8000.0, "idle of large diesels .. fast petrol engines"),
    "gravity": flag(),
    "gravity_acceleration": num("m_per_s2", 9.7, 9.9, "on the earth's surface 9.78-9.83 m/s^2"),
    "require_equal_firing": flag(),
    "flywheel_inertia": num("kgm2", 0.0, 50.0, "0: no flywheel; vehicle diesels 1-5 kg m^2"),
    "flywheel_mass": num("kg", 0.0, 1000.0, "> 0 with a flywheel (engine check)"),
}

CRANKSHAFT = {
    "material": name("a [materials] entry"),
    "crank_radius": num("mm", 15.0, 250.0, "= engine stroke / 2 (engine check)"),
    "throw_angles": Key("numbers", "deg", -360.0, 360.0, count=(N_THROWS, N_THROWS),
                        why=f"{N_THROWS} throws: the 8-cylinder V crankshaft of fem.crankshaft"),
    "main_journal_diameter": num("mm", 20.0, 400.0),
    "main_journal_length": num("mm", 5.0, 300.0),
    "crankpin_diameter": num("mm", 20.0, 400.0),
    "crankpin_length": num("mm", 10.0, 400.0),
    "web_thickness": num("mm", 5.0, 200.0),
    "web_width": num("mm", 20.0, 600.0),
    "counterweights": flag(),
    "counterweight_radius": num("mm", 10.0, 600.0),
    "counterweight_angle": num("deg", 10.0, 180.0),
    "fillet_radius": num("mm", 0.0, 30.0),
    "nose_diameter": num("mm", 10.0, 300.0),
    "nose_length": num("mm", 0.0, 400.0, "0: no nose"),
    "flange_diameter": num("mm", 30.0, 1000.0),
    "flange_thickness": num("mm", 5.0, 200.0),
    "flange_bolt_circle_diameter": num("mm", 20.0, 900.0),
}

LOAD = {
    "rolling_resistance_coefficient": num(None, 0.0, 0.3, "tracked vehicles: 0.03 (hard road) .. 0.2 (soft soil)"),
    "gravity": num("m_per_s2", 9.7, 9.9, "on the earth's surface 9.78-9.83 m/s^2"),
    "sprocket_radius": num("mm", 50.0, 1500.0, "tracked vehicles 0.3-0.35 m"),
    "final_drive_ratio": num(None, 0.5, 30.0, "tracked vehicles 6-10"),
    "load_seats": Key("names", count=(1, 8), why="seats of kind 'load' on one shaft"),
}

COUPLING = {
    "torsional_stiffness": num("Nm_per_rad", 1e3, 1e8, "highly flexible rubber couplings 10^4 .. steel disc "
                               "couplings 10^7 N m/rad"),
    "torsional_damping": num("Nms_per_rad", 0.0, 1e4),
    "radial_stiffness": num("N_per_m", 1e4, 1e10),
    "axial_stiffness": num("N_per_m", 1e4, 1e10),
    "angular_stiffness": num("Nm_per_rad", 1e2, 1e8),
}

TRAIN = {
    "title": Key("str", count=(0, 200)),
    "allow_implausible": flag("accept values outside the plausible ranges"),
    "materials": Key("named_tables", table="material", count=(1, 20), required=True),
    "fe": Key("table", table="fe"),
    "shafts": Key("tables", table="shaft", count=(1, 20), required=True),
    "gear_defaults": Key("table", table="gear", partial=True),
    "gears": Key("tables", table="gear", count=(2, 100), defaults="gear_defaults", required=True),
    "gear_pairs": Key("tables", table="gear_pair", count=(1, 50), required=True),
    "bearing_defaults": Key("table", table="bearing", partial=True),
    "bearings": Key("tables", table="bearing", count=(1, 200), defaults="bearing_defaults", required=True),
    "engine": Key("table", table="engine", required=True),
    "crankshaft": Key("table", table="crankshaft"),
    "load": Key("table", table="load"),
    "coupling": Key("table", table="coupling"),
}

# a shaft file (config.shaft_file, `powertrain modal --shaft FILE.toml`): the shafts and their materials only
SHAFT_FILE = {k: TRAIN[k] for k in ("title", "allow_implausible", "materials", "fe", "shafts")}

SECTIONS = {"train": TRAIN, "material": MATERIAL, "fe": FE, "segment": SEGMENT, "seat": SEAT, "shaft": SHAFT,
            "gear": GEAR, "gear_pair": GEAR_PAIR, "bearing": BEARING, "engine": ENGINE, "crankshaft": CRANKSHAFT,
            "load": LOAD, "coupling": COUPLING}
SECTIONS["shaft_file"] = SHAFT_FILE

# keys that existed and were removed: the reason replaces "unknown key"
REMOVED = {
    ("load", "vehicle_mass"): "removed: it had no effect on the results (the road load is the one that balances "
                              "the engine's mean torque; docs/train_parameters.md, road load)",
}
