/* pyosom.h - what the extension's files share (module.c, simulator.c, build.c,
 * run.c, wavefield.c, convert.c): Python and NumPy (one C-API table for the
 * whole module, held by convert.c), the Simulator object, and the helpers
 * and types each file gives the others.                                     */
#ifndef OSOM_PYOSOM_H
#define OSOM_PYOSOM_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL osom_py_ARRAY_API
#ifndef OSOM_PY_IMPORT_ARRAY
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include "core/sim.h"
#include "core/sim_internal.h"

typedef struct {
    PyObject_HEAD
    osom_model *m;
    osom_data  *d;
    int         busy;          /* a call that uses d is under way (claim below) */
} SimObject;

/* ValueError with printf formatting (PyErr_Format has no %g) (convert.c) */
void osom_py_value_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/* a new 1-d float64 array holding a copy of v[0..n) (convert.c) */
PyObject *osom_py_vector(const double *v, npy_intp n);
/* a new (ny, nx) float64 array for a wave elevation grid (sea_grid, WaveField.grid),
 * or NULL with ValueError naming what (nx, ny >= 1, nx ny <= 1e7) (convert.c) */
PyArrayObject *osom_py_grid_new(const char *what, int nx, int ny);
/* import NumPy's C API into the module's table: 0, or -1 with ImportError
 * set (convert.c; the module's init calls it first) */
int osom_py_numpy_import(void);

/* build s->m and s->d from the Python description of the network (build.c);
 * 0, or -1 with a Python error set */
/* hydro: None, or (omega, heading, exc_re, exc_im, drift or None, A_inf, C, rad_A, rad_B, rad_C),
 * the arrays osom/vessel_hydro.py checked (float64, the shapes of hydro_db.h) */
int osom_py_build_model(SimObject *s, PyObject *nodes, PyObject *comps, PyObject *fluid, PyObject *sea,
                        PyObject *hydro);

/* claim the Simulator for one call (simulator.c): 1, or 0 with RuntimeError set */
int osom_py_sim_claim(SimObject *s);

/* Simulator.run and .stats (run.c), called with the Simulator claimed */
PyObject *osom_py_sim_run(SimObject *self, PyObject *args, PyObject *kw);
PyObject *osom_py_sim_stats(SimObject *self, PyObject *noargs);

/* the types and the wave functions of the module (simulator.c, wavefield.c) */
extern PyTypeObject osom_py_sim_type, osom_py_wave_type, osom_py_live_type;
extern PyMethodDef osom_py_wave_methods[];

#endif
