"""Shaft files (exudyn_model.config.shaft_file): only [materials], [fe], [[shafts]] pass, with the train file's
keys and checks; anything else is refused with a message that names it. The shipped example is the paper train's
intermediate shaft, the same geometry and [fe] settings as in the train file (so the same cache entry)."""
import tomllib

import pytest

from exudyn_model.config.params import ConfigError, load_train
from exudyn_model.config.shaft_file import load_shafts, parse_shafts

MINIMAL = """
[materials.steel]
youngs_modulus_GPa = 210.0
poisson_ratio = 0.3
density_kg_per_m3 = 7850.0

[[shafts]]
name = "rod"
segments = [{ length_mm = 600.0, outer_diameter_mm = 30.0 }]
seats = [{ name = "B1", kind = "bearing", z_center_mm = 15.0, width_mm = 20.0 },
         { name = "B2", kind = "bearing", z_center_mm = 585.0, width_mm = 20.0 }]
"""


def test_a_file_with_only_shafts_and_materials_is_a_shaft_set():
    s = parse_shafts(tomllib.loads(MINIMAL))
    rod = s.shaft("rod").geometry
    assert rod.length == pytest.approx(0.6) and rod.seats[1].z_center == pytest.approx(0.585)
    assert s.fe == load_train().fe  # no [fe]: the train file's defaults
    with pytest.raises(KeyError, match="no shaft 'x'"):
        s.shaft("x")


def test_the_example_is_the_paper_trains_intermediate_shaft():
    s = load_shafts()
    assert [x.name for x in s.shafts] == ["intermediate"]
    train = load_train()
    assert s.shaft("intermediate").geometry == train.shaft("intermediate").geometry and s.fe == train.fe


@pytest.mark.parametrize("edit, match", [
    (lambda t: t + '\n[engine]\nspeed_rpm = 2000.0\n', r"unknown section or key 'engine'.*whole train file goes with "
                                                       r"--config"),
    (lambda t: t + '\n[gearz]\nx = 1\n', r"unknown section or key 'gearz'; allowed keys: title, allow_implausible, "
                                         r"materials, fe, shafts"),
    (lambda t: t.replace('outer_diameter_mm = 30.0', 'outer_diameter_mm = 3.0'),
     r"shafts\[0\] \('rod'\).segments\[0\].outer_diameter_mm = 3.0 is outside the plausible range"),
    (lambda t: t.replace('materials', 'materiels', 1),
     r"unknown section or key 'materiels' \(did you mean 'materials'\?\)"),
    (lambda t: t.split("[[shafts]]")[0].replace("[materials.steel]", "title = 'x'\n[materials.steel]"),
     r"missing section \[\[shafts\]\]"),
])
def test_bad_shaft_files_name_the_key(edit, match):
    with pytest.raises(ConfigError, match=match):
        parse_shafts(tomllib.loads(edit(MINIMAL)))


def test_unreadable_files_are_refused(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[[shafts]\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="is not valid TOML"):
        load_shafts(p)
    with pytest.raises(ConfigError, match="is a directory"):
        load_shafts(tmp_path)
