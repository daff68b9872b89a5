"""osom.hydro: the vessel's hydrodynamic database from a BEM solver (issue 17, Python half).

:class:`VesselHydro` holds frequency-dependent added mass A(w) and radiation damping B(w),
the wave excitation X(w, heading) (Froude-Krylov plus diffraction), A_inf, the hydrostatic
stiffness and the fitted radiation-memory state-space model, in osom's body frame (x forward,
y starboard, z down) and time convention (exp(+i w t)); the C Cummins model consumes it.

Sources: :func:`osom.hydro.bem.solve` (Capytaine, an optional extra: ``pip install
"osom[bem]"``) on :func:`~osom.hydro.bem.hull_mesh` (osom's hull), :func:`~osom.hydro.bem.box_mesh`
or :func:`~osom.hydro.bem.read_mesh` (a file); :func:`from_capytaine` (a Capytaine dataset);
:func:`read_wamit` (WAMIT ``.1``, ``.3``, ``.hst``); :meth:`VesselHydro.from_netcdf`.
The shipped test databases: :func:`shipped`.  The radiation memory: :func:`fit_radiation`.
"""
from pathlib import Path

from .database import DOFS, VesselHydro, capytaine_to_osom, from_capytaine, wrap_heading
from .retardation import fit_radiation, retardation_numerical
from .wamit import read_wamit, write_wamit

__all__ = ["VesselHydro", "DOFS", "capytaine_to_osom", "from_capytaine", "wrap_heading",
           "fit_radiation", "retardation_numerical", "read_wamit", "write_wamit", "shipped"]


def shipped(name: str = "supply_vessel") -> VesselHydro:
    """A shipped database (``osom/data/hydro/NAME.nc``, made by ``scripts/make_hydro_db.py``):
    ``"supply_vessel"`` (osom's hull at the Table 3.1 vessel's dimensions) or ``"box_barge"``
    (100 x 20 x 5 m)."""
    folder = Path(__file__).resolve().parent.parent / "data" / "hydro"
    have = sorted(p.stem for p in folder.glob("*.nc"))
    if name not in have:                    # a path ('../x') or a file name is no database's name
        raise ValueError(f"osom.hydro.shipped: no database {name!r}; shipped: {have}")
    return VesselHydro.from_netcdf(folder / f"{name}.nc")
