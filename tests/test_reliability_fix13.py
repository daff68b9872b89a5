"""Reliability of the public surface against bad input (task fix13; the FMU as a host sees it
is tests/test_fmu_host.py): each test says what it checks and, where it was seen failing
before its fix, what it raised or did then; a test without that note guards what a fix must
keep (it passed before as after)."""
import numpy as np
import pytest

from osom.params import ParamTypeError

BOX = dict(tz=7.0, mass=40e3, volume=9.0, a33=1e4, cs=5.0, cd=1.0, slam_area=9.0, drag_area=9.0,
           waterplane_area=9.0, depth=0.5, v_crane_tip=0.6, a_crane_tip=0.5, eta_crane_tip=0.7)


# -- splash.simplified_method: NumPy numbers are numbers -----------------------------------

@pytest.mark.parametrize("hs", [np.int64(2), np.float32(2.0), np.array(2.0), np.array([2.0])[0]])
def test_simplified_method_takes_numpy_numbers(hs):
    """simplified_method(hs=np.int64(2)) (a NumPy float32, a 0-d array): the result of hs=2.0,
    its values plain floats.  Seen failing: 'simplified_method: hs = np.int64(2), allowed a
    finite number >= 0' (only int and float were numbers)."""
    from osom.splash import simplified_method
    ref = simplified_method(hs=2.0, **BOX)
    got = simplified_method(hs=hs, **BOX)
    assert got == ref
    assert type(got["f_hyd"]) is float and type(got["zeta_a"]) is float


@pytest.mark.parametrize("bad, err, match", [
    (dict(hs=True), ParamTypeError, r"^simplified_method: hs = True \(bool\) has the wrong type: allowed a number$"),
    (dict(tz="7"), ParamTypeError, r"^simplified_method: tz = '7' \(str\) has the wrong type"),
    (dict(mass=np.array([4e4, 5e4])), ParamTypeError, r"^simplified_method: mass = .* of shape \(2,\)\) has the wrong"),
    (dict(depth=np.float64("nan")), ValueError, r"^simplified_method: depth = nan, allowed a finite number >= 0$"),
    (dict(tz=np.int64(0)), ValueError, r"^simplified_method: tz = 0.0, allowed a finite number > 0$"),
])
def test_simplified_method_refuses_what_is_no_number_naming_it(bad, err, match):
    """A bool, a text, an array of two: ParamTypeError naming the argument; NaN and 0 where
    > 0 is needed: ValueError with the range.  Seen failing: hs=True ran as hs = 1 m."""
    from osom.splash import simplified_method
    with pytest.raises(err, match=match):
        simplified_method(**{"hs": 2.0, **BOX, **bad})


# -- weather.tz_to_tp: an empty array is an empty result ------------------------------------

def test_tz_to_tp_of_an_empty_array_is_an_empty_array_of_its_shape():
    """tz_to_tp is elementwise over an array of periods (as NumPy's ufuncs are): an empty one
    gives an empty float array of the same shape, as its docstring says (the decision of
    this round: a legitimate empty result, not an error; its one caller in osom, the scatter
    table's period classes, never passes an empty one)."""
    from osom import weather
    for tz, shape in (([], (0,)), (np.zeros((2, 0)), (2, 0))):
        out = weather.tz_to_tp(tz)
        assert isinstance(out, np.ndarray) and out.shape == shape and out.dtype == float
    assert "empty" in weather.tz_to_tp.__doc__
