"""Reliability of the public surface against bad input (task fix12): each test says what it
checks and, where it was seen failing before its fix, what it raised or did then; a test
without that note guards what a fix must keep (it passed before as after)."""
import math

import numpy as np
import pytest

import osom
import osom.hydro
from osom.params import ParamTypeError


# -- WAMIT files cut inside a period's block ------------------------------------------------

def _wamit_db():
    rng = np.random.default_rng(1)
    nw = 3
    S = rng.normal(size=(nw, 6, 6))
    return osom.hydro.VesselHydro(
        omega=np.array([0.4, 0.8, 1.2]), heading=np.radians([0.0, 90.0]),
        excitation=rng.normal(size=(2, nw, 6)) * 1e5 + 1j * rng.normal(size=(2, nw, 6)) * 1e5,
        added_mass=(S + S.transpose(0, 2, 1)) * 1e6, radiation_damping=np.abs(S) * 1e5,
        added_mass_inf=np.eye(6) * 1e6, hydrostatic_stiffness=np.diag([0, 0, 1e7, 1e9, 1e10, 0.0]))


@pytest.fixture
def wamit_files(tmp_path):
    db = _wamit_db()
    osom.hydro.write_wamit(db, tmp_path / "w")
    return db, tmp_path / "w"


def _cut(path, n_lines):
    lines = path.read_text().splitlines(True)
    path.write_text("".join(lines[:len(lines) - n_lines]))


@pytest.mark.parametrize("ext, drop, what", [
    (".1", 10, r"w\.1: period 5\.23599 s has no lines for \(I, J\) = \(5, 3\), .*\(6, 6\), which 3 other blocks "
               r"of the file hold .*cut short"),
    (".1", 36 * 3 - 1, r"w\.1: period 15\.708 s has no lines for \(I, J\) = \(1, 2\), .*\(6, 6\), which the "
                       r"PER = 0 lines hold"),
    (".3", 2, r"w\.3: period 5\.23599 s, heading 0 deg has no lines for I = 5, 6, which the heading's other "
              r"periods hold .*cut short"),
], ids=["1_last_period", "1_only_one_line_of_a_period", "3_last_heading"])
def test_a_wamit_file_cut_inside_a_period_is_refused_naming_what_is_missing(wamit_files, ext, drop, what):
    """read_wamit of a .1 file whose last period lacks its last 10 (i, j) lines (or holds only
    the first line of its first period), or of a .3 file whose last period and heading lacks
    modes 5 and 6: ValueError naming the file, the period (and heading) and the missing
    entries.  WAMIT omits a coupling that the body's symmetry makes zero, so the same one at
    every period (the module docstring): a period without lines the others hold is a cut.
    Seen failing: the file was read, the missing entries zeros (A, B, X silently wrong)."""
    db, base = wamit_files
    back = osom.hydro.read_wamit(base, rho=db.rho, g=db.g)          # whole: read back
    np.testing.assert_allclose(back.added_mass, db.added_mass, rtol=1e-12)
    _cut(base.with_suffix(ext), drop)
    with pytest.raises(ValueError, match=what):
        osom.hydro.read_wamit(base, rho=db.rho, g=db.g)


def test_a_wamit_file_omitting_the_same_couplings_at_every_period_still_reads(wamit_files):
    """A .1 and a .3 file without the lines of couplings and modes that are zero at every
    period (as WAMIT writes a symmetric body) read, those entries zero."""
    db, base = wamit_files
    for ext, keep in ((".1", lambda s: (s[1], s[2]) not in (("1", "2"), ("2", "1"))),
                      (".3", lambda s: s[2] != "6")):
        p = base.with_suffix(ext)
        p.write_text("".join(line for line in p.read_text().splitlines(True) if keep(line.split())))
    back = osom.hydro.read_wamit(base, rho=db.rho, g=db.g)
    assert back.added_mass[:, 0, 1].tolist() == [0.0] * 3 and back.added_mass_inf[0, 1] == 0.0
    assert back.added_mass[:, 2, 2] == pytest.approx(db.added_mass[:, 2, 2], rel=1e-12)
    assert not back.excitation[..., 5].any() and back.excitation[..., 4].all()

