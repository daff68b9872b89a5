"""The vessel hydrodynamic database (:class:`VesselHydro`): frequency-dependent added mass and
radiation damping, wave excitation per heading, hydrostatic stiffness, and the fitted
radiation-memory state-space model, all in osom's body frame and time convention.

Conventions (the contract between the database and the C Cummins model):

* osom's body frame: x forward, y starboard, z down; rotations about those axes.
* time: a wave component zeta(t) = a cos(omega t - k.x + phase) at the horizontal position x of
  ``ref_point`` gives the force Re{X a exp(i(omega t - k.x + phase))}, X = ``excitation``.
* ``heading``: the direction the waves travel towards, relative to the body x-axis, from x
  towards y (starboard); 0 = following sea, pi = head sea; covering [-pi, pi).

Capytaine (x forward, y port, z up, exp(-i omega t), ``wave_direction`` from x towards port) is
converted once, by :func:`capytaine_to_osom` (an involution: applied twice it gives back its
input): T = diag(1, -1, -1) on translations and rotations (T A T for the matrices, T X for the
vectors), heading = -wave_direction, and the complex conjugate for the time convention.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .._files import atomic_write, netcdf_engine as _engine, read_netcdf   # netCDF4, h5netcdf or SciPy's netCDF 3

__all__ = ["VesselHydro", "DOFS", "capytaine_to_osom", "wrap_heading", "from_capytaine"]

#: the six rigid-body modes, in order (Capytaine's dof names)
DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
#: the frame flip between Capytaine's axes (y port, z up) and osom's (y starboard, z down)
_T = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
_CONVENTION = ("osom body frame (x forward, y starboard, z down), exp(+i omega t), heading = "
               "propagation direction from x towards starboard")


def wrap_heading(beta):
    """Angles (rad) wrapped into [-pi, pi)."""
    b = np.mod(np.asarray(beta, dtype=float) + math.pi, 2.0 * math.pi) - math.pi
    return np.where(b >= math.pi, b - 2.0 * math.pi, b)


def capytaine_to_osom(heading, excitation, added_mass, radiation_damping, added_mass_inf,
                      hydrostatic_stiffness, drift=None):
    """Convert arrays between Capytaine's axes and time convention and osom's (either way:
    the map is its own inverse).

    ``heading`` (nb,) rad becomes -heading wrapped into [-pi, pi) and sorted; ``excitation``
    (nb, nw, 6) becomes T conj(X) (rows reordered with the headings); the (…, 6, 6) matrices
    become T M T; ``drift`` (nb, nw, 6) real becomes T D.  T = diag(1, -1, -1, 1, -1, -1) is
    the rotation diag(1, -1, -1) applied to translations and rotations alike.  Returns a
    tuple in the argument order."""
    h = wrap_heading(-np.asarray(heading, dtype=float))
    order = np.argsort(h, kind="stable")
    X = np.conj(np.asarray(excitation, dtype=complex))[order] * _T
    TT = np.outer(_T, _T)
    mats = [np.asarray(m, dtype=float) * TT for m in (added_mass, radiation_damping, added_mass_inf,
                                                       hydrostatic_stiffness)]
    D = None if drift is None else np.asarray(drift, dtype=float)[order] * _T
    return (h[order], X, *mats, D)


def _arr(name, value, shape, dtype=float):
    try:
        a = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError) as e:
        raise ValueError(f"VesselHydro.{name}: not an array of {np.dtype(dtype).name} ({e})") from None
    if a.shape != shape:
        raise ValueError(f"VesselHydro.{name}: shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"VesselHydro.{name}: non-finite values (NaN or inf); allowed: finite numbers")
    return a


@dataclass
class VesselHydro:
    """A vessel's hydrodynamic model (the contract the C Cummins model consumes).

    Arrays (nw frequencies, nb headings, nr radiation states): ``omega`` (nw,) rad/s strictly
    increasing > 0; ``heading`` (nb,) rad strictly increasing in [-pi, pi); ``excitation``
    (nb, nw, 6) complex, N/m and N m/m per metre of wave amplitude (Froude-Krylov plus
    diffraction); ``added_mass`` and ``radiation_damping`` (nw, 6, 6); ``added_mass_inf``
    (6, 6); ``hydrostatic_stiffness`` (6, 6) about ``ref_point`` with buoyancy and the
    vessel's weight terms (which mass and CoG: ``attrs``); ``rad_A`` (nr, nr), ``rad_B``
    (nr, 6), ``rad_C`` (6, nr): the radiation memory x' = rad_A x + rad_B nu, mu = rad_C x
    (None until :meth:`with_radiation_fit`); ``drift`` (nb, nw, 6) N/m^2 or None;
    ``ref_point`` (3,) m in body coordinates; ``rho`` kg/m^3, ``g`` m/s^2, ``depth`` m (inf:
    deep water); ``attrs`` provenance.  All in osom's frame and time convention (the module
    docstring).  The constructor validates every field and names the one it refuses."""

    omega: np.ndarray
    heading: np.ndarray
    excitation: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    added_mass_inf: np.ndarray
    hydrostatic_stiffness: np.ndarray
    rad_A: np.ndarray | None = None
    rad_B: np.ndarray | None = None
    rad_C: np.ndarray | None = None
    drift: np.ndarray | None = None
    ref_point: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rho: float = 1025.0
    g: float = 9.81
    depth: float = math.inf
    attrs: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("omega", "heading"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim != 1:
                raise ValueError(f"VesselHydro.{name}: shape {a.shape}, expected (n,)")
            setattr(self, name, _arr(name, a, a.shape))
        nw = self.omega.size
        if nw < 1 or np.any(self.omega <= 0) or np.any(np.diff(self.omega) <= 0):
            raise ValueError("VesselHydro.omega: must be > 0 and strictly increasing (rad/s), "
                             f"got {self.omega}")
        nb = self.heading.size
        if nb < 1 or np.any(self.heading < -math.pi) or np.any(self.heading >= math.pi) \
                or np.any(np.diff(self.heading) <= 0):
            raise ValueError("VesselHydro.heading: must be strictly increasing in [-pi, pi) (rad), "
                             f"got {self.heading}")
        self.excitation = _arr("excitation", self.excitation, (nb, nw, 6), complex)
        self.added_mass = _arr("added_mass", self.added_mass, (nw, 6, 6))
        self.radiation_damping = _arr("radiation_damping", self.radiation_damping, (nw, 6, 6))
        self.added_mass_inf = _arr("added_mass_inf", self.added_mass_inf, (6, 6))
        self.hydrostatic_stiffness = _arr("hydrostatic_stiffness", self.hydrostatic_stiffness, (6, 6))
        fit = [x is None for x in (self.rad_A, self.rad_B, self.rad_C)]
        if any(fit) and not all(fit):
            raise ValueError("VesselHydro.rad_A, rad_B, rad_C: give all three or none")
        if not any(fit):
            A = np.asarray(self.rad_A, dtype=float)
            nr = A.shape[0] if A.ndim == 2 else -1
            self.rad_A = _arr("rad_A", A, (nr, nr) if nr >= 0 else (0, 0))
            self.rad_B = _arr("rad_B", self.rad_B, (nr, 6))
            self.rad_C = _arr("rad_C", self.rad_C, (6, nr))
            if nr and np.max(np.linalg.eigvals(self.rad_A).real) >= 0:
                raise ValueError("VesselHydro.rad_A: not stable (an eigenvalue has real part >= 0); "
                                 "allowed: every eigenvalue in the open left half-plane")
        if self.drift is not None:
            self.drift = _arr("drift", self.drift, (nb, nw, 6))
        self.ref_point = _arr("ref_point", self.ref_point, (3,))
        for name, lo in (("rho", 0.0), ("g", 0.0)):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v > lo):
                raise ValueError(f"VesselHydro.{name}: {v}; allowed: finite and > 0")
            setattr(self, name, v)
        self.depth = float(self.depth)
        if not (self.depth > 0) or math.isnan(self.depth):
            raise ValueError(f"VesselHydro.depth: {self.depth}; allowed: > 0 m (inf: deep water)")
        if not isinstance(self.attrs, dict):
            raise ValueError("VesselHydro.attrs: must be a dict")

    @property
    def nr(self) -> int:
        """Number of radiation-memory states (0 before the fit)."""
        return 0 if self.rad_A is None else self.rad_A.shape[0]

    def with_radiation_fit(self, **kwargs) -> "VesselHydro":
        """A copy with ``rad_A``, ``rad_B``, ``rad_C`` fitted by
        :func:`osom.hydro.retardation.fit_radiation` (keyword arguments go to it) and the
        fit's method, orders and errors in ``attrs["radiation_fit"]``.  With
        ``estimate_a_inf=True`` the copy's ``added_mass_inf`` is the one identified with the
        memory (the one the fitted K goes with), the given one kept in
        ``attrs["added_mass_inf_solver"]``."""
        from .retardation import fit_radiation
        solver = self.attrs.get("added_mass_inf_solver")
        a_inf = self.added_mass_inf if solver is None else np.asarray(solver, float)
        fit = fit_radiation(self.omega, self.added_mass, self.radiation_damping, a_inf, **kwargs)
        attrs = dict(self.attrs)
        attrs["radiation_fit"] = fit.report()
        if kwargs.get("estimate_a_inf"):
            attrs["added_mass_inf_solver"] = np.asarray(a_inf).tolist()
            return replace(self, rad_A=fit.A, rad_B=fit.B, rad_C=fit.C, added_mass_inf=fit.a_inf, attrs=attrs)
        attrs.pop("added_mass_inf_solver", None)
        return replace(self, rad_A=fit.A, rad_B=fit.B, rad_C=fit.C, added_mass_inf=a_inf, attrs=attrs)

    # ---- netCDF --------------------------------------------------------------------------
    def to_xarray(self):
        """The database as an xarray Dataset in Capytaine's layout where it fits (dims
        ``omega``, ``influenced_dof``, ``radiating_dof``; complex values split over a
        ``complex`` dim of ``re``, ``im`` as Capytaine's netCDF export does; ``rad_A``, block-
        diagonal, as its nonzeros ``rad_A_row``, ``rad_A_col``, ``rad_A_val``) but in osom's
        frame and convention: the dim ``heading`` replaces ``wave_direction`` (whose sign
        and frame differ), and ``attrs["convention"]`` says so."""
        import json
        import xarray as xr
        dofs = list(DOFS)

        def cplx(a):
            return np.stack([a.real, a.imag], axis=-1)
        v = {
            "added_mass": (("omega", "influenced_dof", "radiating_dof"), self.added_mass),
            "radiation_damping": (("omega", "influenced_dof", "radiating_dof"), self.radiation_damping),
            "added_mass_inf": (("influenced_dof", "radiating_dof"), self.added_mass_inf),
            "hydrostatic_stiffness": (("influenced_dof", "radiating_dof"), self.hydrostatic_stiffness),
            "excitation_force": (("heading", "omega", "influenced_dof", "complex"), cplx(self.excitation)),
            "ref_point": (("space_coordinate",), self.ref_point),
        }
        if self.drift is not None:
            v["drift_force"] = (("heading", "omega", "influenced_dof"), self.drift)
        if self.rad_A is not None:
            r, c = np.nonzero(self.rad_A)                # block-diagonal: stored sparse (COO)
            v["rad_A_row"] = (("rad_nonzero",), r.astype(np.int32))
            v["rad_A_col"] = (("rad_nonzero",), c.astype(np.int32))
            v["rad_A_val"] = (("rad_nonzero",), self.rad_A[r, c])
            v["rad_B"] = (("rad_state", "radiating_dof"), self.rad_B)
            v["rad_C"] = (("influenced_dof", "rad_state"), self.rad_C)
        attrs = {"convention": _CONVENTION, "rho": self.rho, "g": self.g,
                 "water_depth": self.depth if math.isfinite(self.depth) else "inf",
                 "osom_attrs": json.dumps(self.attrs, default=_json_default)}
        return xr.Dataset(v, coords={"omega": self.omega, "heading": self.heading,
                                     "influenced_dof": dofs, "radiating_dof": dofs,
                                     "complex": ["re", "im"], "space_coordinate": ["x", "y", "z"]},
                          attrs=attrs)

    def to_netcdf(self, path) -> Path:
        """Write :meth:`to_xarray` to ``path`` (netCDF; SciPy's netCDF 3 engine unless netCDF4
        or h5netcdf is installed), beside it first and renamed over it, so an interrupted
        write never leaves a torn file.  Returns the path."""
        return atomic_write(path, lambda tmp: self.to_xarray().to_netcdf(tmp, engine=_engine()))

    @classmethod
    def from_xarray(cls, ds) -> "VesselHydro":
        """Read a Dataset written by :meth:`to_xarray` (osom's convention)."""
        import json
        if ds.attrs.get("convention") != _CONVENTION:
            raise ValueError("VesselHydro.from_xarray: the dataset is not in osom's convention "
                             "(no attrs['convention']); a Capytaine dataset goes through from_capytaine")
        missing = [k for k in _REQUIRED if k not in ds] + [f"attrs[{k!r}]" for k in ("rho", "g") if k not in ds.attrs]
        if missing:
            raise ValueError(f"VesselHydro.from_xarray: the dataset has no {', '.join(missing)} (a dataset "
                             "VesselHydro.to_xarray wrote has them all)")

        where = "VesselHydro.from_xarray: the dataset's"
        for dim in ("influenced_dof", "radiating_dof"):     # by their names: a dataset reordered keeps its meaning
            if dim in ds.coords and sorted(ds[dim].values.tolist()) != sorted(DOFS):
                raise ValueError(f"{where} {dim} must be the six rigid-body dofs {DOFS}, not "
                                 f"{ds[dim].values.tolist()}")
        ds = ds.sel({d: list(DOFS) for d in ("influenced_dof", "radiating_dof") if d in ds.coords})
        if ds.sizes.get("complex") != 2:
            raise ValueError(f"{where} complex dimension must hold the real and imaginary parts (2), not "
                             f"{ds.sizes.get('complex')}")
        numbers = {}
        for key in ("rho", "g"):
            v = ds.attrs[key]
            try:
                numbers[key] = float(v)
            except (TypeError, ValueError):
                raise ValueError(f"{where} attrs[{key!r}] = {v!r} is not a number") from None
        try:
            attrs = json.loads(ds.attrs.get("osom_attrs", "{}"))
        except (TypeError, ValueError) as e:
            raise ValueError(f"{where} attrs['osom_attrs'] is not the JSON osom wrote: {e}") from None

        def get(name, *dims):
            return ds[name].transpose(*dims).values if name in ds else None
        exc = get("excitation_force", "heading", "omega", "influenced_dof", "complex")
        rad_A = None
        if "rad_A_val" in ds:
            nr = ds.sizes["rad_state"]
            ij = [ds[k].values for k in ("rad_A_row", "rad_A_col")]
            if any(a.dtype.kind not in "iu" or a.size and (a.min() < 0 or a.max() >= nr) for a in ij):
                raise ValueError(f"{where} rad_A_row and rad_A_col must be whole indices in [0, {nr}) "
                                 f"(rad_state has {nr} states)")
            rad_A = np.zeros((nr, nr))
            rad_A[ij[0], ij[1]] = ds["rad_A_val"].values
        fit = {"rad_A": rad_A,
               "rad_B": get("rad_B", "rad_state", "radiating_dof"),
               "rad_C": get("rad_C", "influenced_dof", "rad_state")}
        depth = ds.attrs.get("water_depth", "inf")
        mat = ("influenced_dof", "radiating_dof")
        return cls(omega=ds["omega"].values, heading=ds["heading"].values,
                   excitation=exc[..., 0] + 1j * exc[..., 1],
                   added_mass=get("added_mass", "omega", *mat),
                   radiation_damping=get("radiation_damping", "omega", *mat),
                   added_mass_inf=get("added_mass_inf", *mat), hydrostatic_stiffness=get("hydrostatic_stiffness", *mat),
                   drift=get("drift_force", "heading", "omega", "influenced_dof"),
                   ref_point=ds["ref_point"].values, rho=numbers["rho"], g=numbers["g"],
                   depth=math.inf if depth == "inf" else float(depth), attrs=attrs, **fit)

    @classmethod
    def from_netcdf(cls, path) -> "VesselHydro":
        """Read a file written by :meth:`to_netcdf`; ``attrs["netcdf"]`` records the path.  A
        Capytaine netCDF dataset goes through :func:`from_capytaine` instead."""
        out = cls.from_xarray(read_netcdf(path, "VesselHydro.from_netcdf's path", _engine()))
        out.attrs["netcdf"] = str(path)
        return out


#: the variables every dataset of osom's convention holds (VesselHydro.to_xarray writes them)
_REQUIRED = ("omega", "heading", "excitation_force", "added_mass", "radiation_damping", "added_mass_inf",
             "hydrostatic_stiffness", "ref_point")


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def _asymmetry(M) -> float:
    """max over pairs i != j and frequencies of |M_ij - M_ji| / (2 max_w sqrt(|M_ii M_jj|)):
    the asymmetry of a BEM matrix relative to its diagonal's size over the frequencies (0 for
    an exactly symmetric one)."""
    M = np.asarray(M, dtype=float)
    M = M[None] if M.ndim == 2 else M
    d = np.abs(np.diagonal(M, axis1=1, axis2=2))
    scale = np.sqrt(d[:, :, None] * d[:, None, :]).max(axis=0)[None]
    diff = np.abs(M - M.transpose(0, 2, 1))
    ok = scale > 1e-12 * max(1e-300, float(scale.max()))
    return float(np.max(np.where(ok, diff / (2 * np.where(ok, scale, 1.0)), 0.0)))


def from_capytaine(ds, *, added_mass_inf=None, symmetrise=True, attrs=None) -> VesselHydro:
    """A :class:`VesselHydro` from a Capytaine dataset (``xarray.Dataset`` from
    ``BEMSolver.fill_dataset``, or the path of one Capytaine wrote with
    ``capytaine.io.xarray.export_dataset``/``separate_complex_values``), converted once to
    osom's frame and convention (:func:`capytaine_to_osom`).

    It needs the six rigid-body dofs (Surge .. Yaw), ``added_mass``, ``radiation_damping``,
    ``excitation_force`` (or ``Froude_Krylov_force`` + ``diffraction_force``) and
    ``hydrostatic_stiffness``.  ``A_inf`` is the dataset's added mass at omega = inf if it
    has one, else ``added_mass_inf`` (6, 6, Capytaine's frame) must be given.  Zero and
    infinite frequencies are dropped from the tables.  The reference point is the rotation
    centre (``rotation_center``, default the origin), and the excitation's phase is moved
    from the mesh origin (where Capytaine refers the wave) to that point.

    A(w), B(w) and A_inf are symmetric in theory (Green's theorem); a panel solution is so only
    to its discretisation error.  ``symmetrise`` (default) replaces them by (M + M^T)/2 and
    records the removed asymmetry, max |M_ij - M_ji| / (2 max_w sqrt(M_ii M_jj)), in
    ``attrs["asymmetry"]``."""
    import xarray as xr
    src = None
    if not isinstance(ds, xr.Dataset):
        src = str(ds)
        ds = read_netcdf(ds, "from_capytaine's ds", _engine())
    if "complex" in ds.dims:
        from capytaine.io.xarray import merge_complex_values   # only needed for Capytaine's own files
        ds = merge_complex_values(ds)
    for dim in ("influenced_dof", "radiating_dof"):
        if dim not in ds.dims or set(DOFS) - set(ds[dim].values.tolist()):
            raise ValueError(f"from_capytaine: the dataset's {dim} must hold the six rigid-body dofs {DOFS}")
    ds = ds.sel(influenced_dof=list(DOFS), radiating_dof=list(DOFS))
    for k in ("added_mass", "radiation_damping", "hydrostatic_stiffness"):
        if k not in ds:
            raise ValueError(f"from_capytaine: the dataset has no {k!r}")
    if "excitation_force" not in ds:
        if "Froude_Krylov_force" in ds and "diffraction_force" in ds:
            ds = ds.assign(excitation_force=ds["Froude_Krylov_force"] + ds["diffraction_force"])
        else:
            raise ValueError("from_capytaine: the dataset has no 'excitation_force'")
    for k in ("wave_direction", "omega"):
        if k not in ds.dims:
            ds = ds.expand_dims(k) if k in ds.coords else ds
            if k not in ds.dims:
                raise ValueError(f"from_capytaine: the dataset has no dimension {k!r}")
    for k in ("water_depth", "rho", "g", "forward_speed"):
        if k in ds.dims:
            if ds.sizes[k] != 1:
                raise ValueError(f"from_capytaine: one {k} at a time (the dataset has {ds.sizes[k]})")
            ds = ds.isel({k: 0})
    if "forward_speed" in ds.coords and float(ds["forward_speed"]) != 0.0:
        raise ValueError("from_capytaine: forward_speed must be 0 (osom's database is at zero speed)")
    om = ds["omega"].values
    if added_mass_inf is None:
        if not np.any(np.isinf(om)):
            raise ValueError("from_capytaine: the dataset has no omega = inf for A_inf; solve it "
                             "(Capytaine solves radiation at omega=np.inf) or pass added_mass_inf")
        added_mass_inf = ds["added_mass"].sel(omega=np.inf).values
    fin = np.isfinite(om) & (om > 0)
    d = ds.isel(omega=np.flatnonzero(fin)).sortby("omega")
    X = d["excitation_force"].transpose("wave_direction", "omega", "influenced_dof").values
    beta = d["wave_direction"].values
    rc = d["rotation_center"].values if "rotation_center" in d.coords or "rotation_center" in d else np.zeros(3)
    if "wavenumber" in d.coords:
        k = d["wavenumber"].values
    else:
        k = d["omega"].values ** 2 / float(d["g"])
    # Capytaine refers the wave to the mesh origin: X_ref = X exp(-i k (xr cos b + yr sin b))
    shift = np.exp(-1j * k[None, :] * (rc[0] * np.cos(beta) + rc[1] * np.sin(beta))[:, None])
    X = X * shift[:, :, None]
    A = d["added_mass"].transpose("omega", "influenced_dof", "radiating_dof").values
    B = d["radiation_damping"].transpose("omega", "influenced_dof", "radiating_dof").values
    C = ds["hydrostatic_stiffness"].transpose("influenced_dof", "radiating_dof").values
    asym = {name: _asymmetry(M) for name, M in (("added_mass", A), ("radiation_damping", B),
                                                  ("added_mass_inf", added_mass_inf))}
    if symmetrise:
        A, B = 0.5 * (A + A.transpose(0, 2, 1)), 0.5 * (B + B.transpose(0, 2, 1))
        added_mass_inf = 0.5 * (np.asarray(added_mass_inf) + np.asarray(added_mass_inf).T)
    h, X, A, B, Ainf, C, _ = capytaine_to_osom(beta, X, A, B, added_mass_inf, C)
    depth = float(d["water_depth"]) if "water_depth" in d.coords else math.inf
    a = {"source": "capytaine", "capytaine_version": ds.attrs.get("capytaine_version", "?"),
         "asymmetry": asym, "symmetrised": bool(symmetrise)}
    if "center_of_mass" in ds.coords or "center_of_mass" in ds:
        a["center_of_mass_osom"] = (np.asarray(ds["center_of_mass"].values, float) * _T[:3]).tolist()
    if src:
        a["netcdf"] = src
    a.update(attrs or {})
    return VesselHydro(omega=d["omega"].values, heading=h, excitation=X, added_mass=A,
                       radiation_damping=B, added_mass_inf=Ainf, hydrostatic_stiffness=C,
                       ref_point=np.asarray(rc, float) * _T[:3], rho=float(d["rho"]), g=float(d["g"]),
                       depth=depth, attrs=a)
