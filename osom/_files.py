"""Writing files so that an interrupted write leaves a valid one: the one helper every
writer of osom uses (results tables, netCDF datasets, hydrodynamic databases, WAMIT files,
summaries), the netCDF engine they share, and the one netCDF reader of a user's file."""
from __future__ import annotations

import errno
import os
from pathlib import Path
from typing import Callable


def atomic_write(path, write: Callable) -> Path:
    """``write(tmp)`` to a hidden temporary file beside ``path`` (named by the process, so two
    processes never share one), then rename it over ``path``: a reader never sees half a
    file, and an interrupted write leaves the previous file (or none) and no temporary."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    if not path.parent.is_dir():
        raise FileNotFoundError(errno.ENOENT, f"no such folder {str(path.parent)!r} for the file", str(path))
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as e:
        if e.filename is not None and os.fspath(e.filename) == os.fspath(tmp):
            # the error names the user's file, not the hidden temporary it was written to
            raise type(e)(e.errno, e.strerror, str(path)) from e
        raise
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def netcdf_engine() -> str:
    """xarray's netCDF engine: netCDF4 or h5netcdf where installed, else SciPy's netCDF 3."""
    for mod, name in (("netCDF4", "netcdf4"), ("h5netcdf", "h5netcdf")):
        try:
            __import__(mod)
            return name
        except ImportError:
            pass
    return "scipy"


def read_netcdf(path, what: str, engine: str | None = None):
    """The Dataset of the netCDF file ``path``, loaded and the file closed (``engine``:
    xarray's, None for its default).  ``what`` names the argument the path came in, for
    the message: a file that is no netCDF, or one cut short (a copy or a write that
    stopped), raises ValueError naming ``what``, the path and the reader's own complaint,
    which alone names neither (SciPy's reader says "cannot mmap an empty file" or speaks
    of dtype sizes).  A missing or unreadable file keeps its FileNotFoundError or
    PermissionError."""
    import xarray as xr
    kw = {} if engine is None else {"engine": engine}
    try:
        with xr.open_dataset(path, **kw) as ds:
            return ds.load()
    except (FileNotFoundError, PermissionError):
        raise
    except (ValueError, TypeError, OSError, IndexError, KeyError, EOFError) as e:
        why = " ".join(str(e).split())
        raise ValueError(f"{what} = {os.fspath(path)!r} is not a readable netCDF file (empty, cut short or "
                         f"another format): {type(e).__name__}: {why}") from None
