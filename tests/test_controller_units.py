"""The position controller's units follow its actuator (issue 15, section 3).

The controller's reference, measurement, error and their filter states are in the unit of
the position it reads: the rod's extension in m on a cylinder, the angle in rad on a motor
or the crane's slew.  The name table says so with the unit ``[link]`` (csrc/base/comp.h,
OSOM_UNIT_LINK), which the core replaces when the model is finalised and
``Case.param_unit`` replaces in a parameter's unit.  Before, every controller was labelled
m and m s whatever it drove, and the joint motor's position output m.
"""
import pytest

import osom

#: the controller's states and signals in its actuator's position unit, and its integral
POSITION = ("r_f", "y_f", "d_f", "ref", "ref_f", "meas_f", "error")
INTEGRAL = ("ie",)


def _units(case):
    res = osom.Simulator(case).run(dt_out=case.t_end)
    return res.units, res.to_dataframe().attrs["units"]


def _check(units, ctrl, pos):
    for name in POSITION:
        assert units[f"{ctrl}.{name}"] == pos, (ctrl, name)
    for name in INTEGRAL:
        assert units[f"{ctrl}.{name}"] == f"{pos} s", (ctrl, name)
    assert units[f"{ctrl}.u"] == "m^2"                     # the valve opening it commands


@pytest.fixture(scope="module")
def crane_operation():
    case = osom.cases.crane_operation(t_end=0.1)
    return case, *_units(case)


def test_crane_operation_slew_controller_in_rad(crane_operation):
    """The slew controller reads the joint motor's slew angle (rad)."""
    case, units, frame_units = crane_operation
    _check(units, "slew_ctrl", "rad")
    _check(frame_units, "slew_ctrl", "rad")
    assert case.param_unit("slew_ctrl.v_max") == "rad/s"
    assert case.param_unit("slew_ctrl.kp") == "m^2/rad"
    assert case.param_unit("slew_ctrl.x_init") == "rad"
    assert case.param_unit("slew_ctrl.init.ie") == "rad s"


def test_crane_operation_cylinder_controllers_in_m(crane_operation):
    """The boom and jib controllers read their joint cylinders' rod extension (m),
    which the case's schedules are in (cylinder_length(...) - l_closed)."""
    case, units, _ = crane_operation
    for ctrl in ("boom_ctrl", "jib_ctrl"):
        _check(units, ctrl, "m")
        assert case.param_unit(f"{ctrl}.v_max") == "m/s"


def test_rigs_controllers_follow_their_actuator():
    """The single cylinder's controller in m, the swing motor's in rad."""
    units, _ = _units(osom.cases.single_cylinder(t_end=0.01))
    _check(units, "controller", "m")
    units, _ = _units(osom.cases.swing_motor(t_end=0.01))
    _check(units, "controller", "rad")


def test_name_table_says_link_unit_and_errors_resolve_it():
    """The type's table keeps the placeholder; an out-of-range value names the
    resolved unit."""
    params = {p["name"]: p["unit"] for p in osom.component_types()["controller"]["params"]}
    assert params["v_max"] == "[link]/s" and params["schedule_x"] == "[link]"
    outs = {name: unit for name, unit, *_ in osom.component_types()["joint_motor"]["outputs"]}
    assert outs["position"] == "rad" and outs["velocity"] == "rad/s"
    case = osom.cases.crane_operation(t_end=0.1)
    with pytest.raises(ValueError, match=r"slew_ctrl\.v_max = -1 is out of range: allowed \(0, inf\] rad/s"):
        case.with_params({"slew_ctrl.v_max": -1.0})


def test_the_parameter_listing_resolves_the_link_unit():
    """``Case.describe()`` (and so ``osom params``) lists each parameter with the unit the
    case gives it: the slew controller's speed limit in rad/s, the boom's in m/s, and no
    row keeps the table's placeholder."""
    rows = osom.cases.crane_operation(hs=0.0, t_end=1.0).describe(states=True).set_index("name")
    assert rows.loc["slew_ctrl.v_max", "unit"] == "rad/s"
    assert rows.loc["boom_ctrl.v_max", "unit"] == "m/s"
    assert rows.loc["slew_ctrl.init.ie", "unit"] == "rad s"
    assert not rows["unit"].astype(str).str.contains(r"\[link\]").any()
