"""Vehicle parameters: the X500 file, derived values, and errors naming file and key."""

import dataclasses

import pytest

from companion.core.errors import ConfigError, InvalidInput
from sim.vehicle_file import default_vehicle, default_vehicle_path, load_vehicle

GOOD = """\
name: test_quad
mass_kg: 1.5
arm_length_m: 0.2
inertia_kg_m2: {xx: 0.015, yy: 0.015, zz: 0.03}
motor_max_thrust_n: 7.0
motor_time_constant_up_s: 0.02
motor_time_constant_down_s: 0.03
yaw_torque_per_thrust_m: 0.015
drag_horizontal_n_s_m: 0.2
drag_vertical_n_s_m: 0.0
"""


def write(tmp_path, text):
    path = tmp_path / "quad.yaml"
    path.write_text(text)
    return path


def test_default_vehicle_is_a_two_kilogram_x500_that_can_climb():
    x500 = default_vehicle()
    assert x500.name == "quad_x500"
    assert x500.mass_kg == pytest.approx(2.0)
    assert x500.hover_thrust_n == pytest.approx(2.0 * 9.80665)
    assert x500.hover_thrust_per_motor_n == pytest.approx(x500.hover_thrust_n / 4)
    assert 1.5 < x500.thrust_to_weight < 2.5
    assert x500.hover_throttle == pytest.approx(1 / x500.thrust_to_weight)
    assert default_vehicle_path().name == "quad_x500.yaml"


def test_a_complete_file_loads_with_its_values(tmp_path):
    quad = load_vehicle(write(tmp_path, GOOD))
    assert (quad.name, quad.mass_kg, quad.izz_kg_m2, quad.drag_vertical_n_s_m) == \
        ("test_quad", 1.5, 0.03, 0.0)
    assert quad.max_total_thrust_n == pytest.approx(28.0)


@pytest.mark.parametrize("edit, key", [
    (lambda t: t.replace("mass_kg: 1.5\n", ""), "mass_kg"),
    (lambda t: t.replace("mass_kg: 1.5", "mass_kg: heavy"), "mass_kg"),
    (lambda t: t.replace("mass_kg: 1.5", "mass_kg: -1"), "mass_kg"),
    (lambda t: t.replace("zz: 0.03", "zz: 0"), "inertia_kg_m2.zz"),
    (lambda t: t.replace("zz: 0.03", "zx: 0.03"), "inertia_kg_m2.zx"),
    (lambda t: t + "colour: red\n", "colour"),
    (lambda t: t.replace("motor_max_thrust_n: 7.0", "motor_max_thrust_n: 3.0"),
     "motor_max_thrust_n"),   # four 3 N motors cannot lift 1.5 kg
    (lambda t: t.replace("drag_vertical_n_s_m: 0.0", "drag_vertical_n_s_m: .nan"),
     "drag_vertical_n_s_m"),
])
def test_bad_files_are_config_errors_naming_file_and_key(tmp_path, edit, key):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(ConfigError) as err:
        load_vehicle(path)
    assert err.value.key == key
    assert err.value.file == str(path)


def test_missing_file_and_non_mapping_are_config_errors(tmp_path):
    with pytest.raises(ConfigError):
        load_vehicle(tmp_path / "nope.yaml")
    with pytest.raises(ConfigError):
        load_vehicle(write(tmp_path, "- 1\n- 2\n"))


def test_building_params_in_code_validates_too():
    with pytest.raises(InvalidInput):
        dataclasses.replace(default_vehicle(), arm_length_m=0.0)
