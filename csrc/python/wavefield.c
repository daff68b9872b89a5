/* wavefield.c - the extension's waves (marine/waves.h): spectra, their moments,
 * spreading, wave numbers, the discretisation into components, osom's random
 * generator, and the WaveField type (a built osom_sea: elevation, pressure,
 * k, m0).                                                                   */
#include "pyosom.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include "marine/waves.h"


/* a float64 array copy-or-view of o whose entries are all finite (and >= lo
 * when check_lo); NULL with ValueError naming `what` otherwise */
static PyArrayObject *finite_array(PyObject *o, const char *what, int check_lo, double lo)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_FROM_OTF(o, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (!a) {
        if (PyErr_ExceptionMatches(PyExc_TypeError) || PyErr_ExceptionMatches(PyExc_ValueError)) {
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "%s must be a number or an array of numbers, not %s", what, Py_TYPE(o)->tp_name);
        }
        return NULL;
    }
    const double *v = PyArray_DATA(a);
    npy_intp n = PyArray_SIZE(a);
    for (npy_intp i = 0; i < n; i++)
        if (!isfinite(v[i]) || (check_lo && v[i] < lo)) {
            if (check_lo) osom_py_value_error("%s[%zd] = %g is out of range: allowed [%g, inf)", what, (Py_ssize_t)i, v[i], lo);
            else osom_py_value_error("%s[%zd] = %g is not finite", what, (Py_ssize_t)i, v[i]);
            Py_DECREF(a);
            return NULL;
        }
    return a;
}

/* an output array of a's shape */
static PyArrayObject *like(PyArrayObject *a)
{
    return (PyArrayObject *)PyArray_SimpleNew(PyArray_NDIM(a), PyArray_DIMS(a), NPY_DOUBLE);
}

/* spec = ("jonswap", hs, tp, gamma) or ("table", omega_table, S_table);
 * table arrays are held in *hold[0..1] (caller releases with Py_XDECREF)     */
static int parse_spectrum(PyObject *spec, osom_spectrum *sp, PyArrayObject **hold)
{
    hold[0] = hold[1] = NULL;
    memset(sp, 0, sizeof *sp);
    const char *kind;
    PyObject *a, *b, *c = NULL;
    if (!PyTuple_Check(spec) || !PyArg_ParseTuple(spec, "sOO|O", &kind, &a, &b, &c)) {
        PyErr_Clear();
        PyErr_SetString(PyExc_ValueError, "spectrum must be ('jonswap', hs, tp, gamma) or ('table', omega_table, S_table)");
        return -1;
    }
    char err[OSOM_ERRLEN];
    if (!strcmp(kind, "jonswap")) {
        sp->kind = OSOM_SPEC_JONSWAP;
        sp->hs = PyFloat_AsDouble(a);
        sp->tp = PyErr_Occurred() ? 0 : PyFloat_AsDouble(b);
        sp->gamma = PyErr_Occurred() ? 0 : (c ? PyFloat_AsDouble(c) : 3.3);
        if (PyErr_Occurred()) {
            PyErr_Clear();
            PyErr_SetString(PyExc_ValueError, "hs, tp and gamma must be numbers");
            return -1;
        }
    } else if (!strcmp(kind, "table")) {
        sp->kind = OSOM_SPEC_TABLE;
        hold[0] = finite_array(a, "omega_table", 0, 0);
        if (!hold[0]) return -1;
        hold[1] = finite_array(b, "S_table", 0, 0);
        if (!hold[1]) return -1;
        if (PyArray_NDIM(hold[0]) != 1 || PyArray_NDIM(hold[1]) != 1 || PyArray_SIZE(hold[0]) != PyArray_SIZE(hold[1])) {
            PyErr_Format(PyExc_ValueError, "omega_table and S_table must be 1-d arrays of one length, got sizes %zd and %zd",
                         (Py_ssize_t)PyArray_SIZE(hold[0]), (Py_ssize_t)PyArray_SIZE(hold[1]));
            return -1;
        }
        if (PyArray_SIZE(hold[0]) > INT32_MAX) { PyErr_SetString(PyExc_ValueError, "spectrum table is too long"); return -1; }
        sp->n = (int)PyArray_SIZE(hold[0]);
        sp->w = PyArray_DATA(hold[0]);
        sp->s = PyArray_DATA(hold[1]);
    } else {
        PyErr_Format(PyExc_ValueError, "spectrum kind '%s' is unknown: allowed 'jonswap', 'table'", kind);
        return -1;
    }
    if (osom_spectrum_check(sp, err)) { PyErr_SetString(PyExc_ValueError, err); return -1; }
    return 0;
}

static PyObject *spectrum_on(const osom_spectrum *sp, PyObject *omega)
{
    PyArrayObject *w = finite_array(omega, "omega", 1, 0.0);
    if (!w) return NULL;
    PyArrayObject *out = like(w);
    if (!out) { Py_DECREF(w); return NULL; }
    const double *wv = PyArray_DATA(w);
    double *sv = PyArray_DATA(out);
    npy_intp n = PyArray_SIZE(w);
    for (npy_intp i = 0; i < n; i++) sv[i] = osom_spectrum_eval(sp, wv[i]);
    Py_DECREF(w);
    return (PyObject *)out;
}

static PyObject *core_jonswap(PyObject *self, PyObject *args, PyObject *kw)
{
    (void)self;
    static char *kwlist[] = {"omega", "hs", "tp", "gamma", NULL};
    PyObject *omega;
    osom_spectrum sp = {0};
    sp.kind = OSOM_SPEC_JONSWAP;
    sp.gamma = 3.3;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "Odd|d", kwlist, &omega, &sp.hs, &sp.tp, &sp.gamma)) return NULL;
    char err[OSOM_ERRLEN];
    if (osom_spectrum_check(&sp, err)) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    return spectrum_on(&sp, omega);
}

static PyObject *core_spectrum(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *spec, *omega;
    if (!PyArg_ParseTuple(args, "OO", &spec, &omega)) return NULL;
    osom_spectrum sp;
    PyArrayObject *hold[2];
    PyObject *r = NULL;
    if (parse_spectrum(spec, &sp, hold) == 0) r = spectrum_on(&sp, omega);
    Py_XDECREF(hold[0]);
    Py_XDECREF(hold[1]);
    return r;
}

static int check_band(double w_lo, double w_hi)
{
    if (!isfinite(w_lo) || w_lo < 0) { osom_py_value_error("w_lo = %g is out of range: allowed [0, inf) rad/s", w_lo); return -1; }
    if (!isfinite(w_hi) || !(w_hi > w_lo)) { osom_py_value_error("w_hi = %g is out of range: allowed (w_lo = %g, inf) rad/s", w_hi, w_lo); return -1; }
    return 0;
}

static PyObject *core_spectrum_moment(PyObject *self, PyObject *args, PyObject *kw)
{
    (void)self;
    static char *kwlist[] = {"spectrum", "w_lo", "w_hi", "order", NULL};
    PyObject *spec;
    double lo, hi;
    int order = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "Odd|i", kwlist, &spec, &lo, &hi, &order)) return NULL;
    if (check_band(lo, hi)) return NULL;
    if (order < 0 || order > 4) { PyErr_Format(PyExc_ValueError, "order = %d is out of range: allowed 0..4", order); return NULL; }
    osom_spectrum sp;
    PyArrayObject *hold[2];
    PyObject *r = NULL;
    if (parse_spectrum(spec, &sp, hold) == 0) r = PyFloat_FromDouble(osom_spectrum_moment(&sp, lo, hi, order));
    Py_XDECREF(hold[0]);
    Py_XDECREF(hold[1]);
    return r;
}

static int spreading_kind(const char *name, int *kind)
{
    if (!name || !strcmp(name, "none")) *kind = OSOM_SPREAD_NONE;
    else if (!strcmp(name, "cos2s")) *kind = OSOM_SPREAD_COS2S;
    else if (!strcmp(name, "cosn")) *kind = OSOM_SPREAD_COSN;
    else {
        PyErr_Format(PyExc_ValueError, "spreading = '%s' is unknown: allowed None, 'cos2s', 'cosn'", name);
        return -1;
    }
    return 0;
}

static PyObject *core_spreading(PyObject *self, PyObject *args)
{
    (void)self;
    const char *name;
    double param;
    PyObject *o;
    if (!PyArg_ParseTuple(args, "sdO", &name, &param, &o)) return NULL;
    int kind;
    if (spreading_kind(name, &kind)) return NULL;
    if (kind == OSOM_SPREAD_NONE) { PyErr_SetString(PyExc_ValueError, "spreading must be 'cos2s' or 'cosn'"); return NULL; }
    if (!(param > 0 && param <= 1000)) {
        osom_py_value_error("%s = %g is out of range: allowed (0, 1000]", kind == OSOM_SPREAD_COS2S ? "s" : "n", param);
        return NULL;
    }
    PyArrayObject *d = finite_array(o, "dtheta", 0, 0);
    if (!d) return NULL;
    PyArrayObject *out = like(d);
    if (!out) { Py_DECREF(d); return NULL; }
    const double *dv = PyArray_DATA(d);
    double *ov = PyArray_DATA(out);
    for (npy_intp i = 0; i < PyArray_SIZE(d); i++) ov[i] = osom_spreading(kind, param, dv[i]);
    Py_DECREF(d);
    return (PyObject *)out;
}

static int check_depth(double depth)
{
    if (!(depth > 0)) {   /* NaN too */
        osom_py_value_error("depth = %g is out of range: allowed (0, inf] m (None or inf = deep water)", depth);
        return -1;
    }
    return 0;
}

static PyObject *core_wave_number(PyObject *self, PyObject *args, PyObject *kw)
{
    (void)self;
    static char *kwlist[] = {"omega", "depth", "g", NULL};
    PyObject *o;
    double depth = INFINITY, g = OSOM_WAVE_G;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|dd", kwlist, &o, &depth, &g)) return NULL;
    if (check_depth(depth)) return NULL;
    if (!(g > 0) || !isfinite(g)) { osom_py_value_error("g = %g is out of range: allowed (0, inf) m/s^2", g); return NULL; }
    PyArrayObject *w = finite_array(o, "omega", 1, 0.0);
    if (!w) return NULL;
    PyArrayObject *out = like(w);
    if (!out) { Py_DECREF(w); return NULL; }
    const double *wv = PyArray_DATA(w);
    double *kv = PyArray_DATA(out);
    for (npy_intp i = 0; i < PyArray_SIZE(w); i++) kv[i] = osom_wave_number(wv[i], depth, g);
    Py_DECREF(w);
    return (PyObject *)out;
}

static int parse_seed(PyObject *o, uint64_t *seed)
{
    if (!PyLong_Check(o)) {
        PyErr_Format(PyExc_ValueError, "seed must be an integer in [0, 2**64), not %s", Py_TYPE(o)->tp_name);
        return -1;
    }
    unsigned long long v = PyLong_AsUnsignedLongLong(o);
    if (v == (unsigned long long)-1 && PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "seed = %R is out of range: allowed [0, 2**64)", o);
        return -1;
    }
    *seed = (uint64_t)v;
    return 0;
}

static PyObject *core_discretise(PyObject *self, PyObject *args, PyObject *kw)
{
    (void)self;
    static char *kwlist[] = {"spectrum", "method", "nw", "w_lo", "w_hi", "random_frequency", "spreading",
                             "spread", "nd", "heading", "seed", NULL};
    PyObject *spec, *seed_o = NULL;
    const char *method, *spreading = NULL;
    osom_wave_opts o;
    memset(&o, 0, sizeof o);
    o.nd = 1;
    o.spread = 1.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "Osiddpzdid|O", kwlist, &spec, &method, &o.nw, &o.w_lo, &o.w_hi,
                                     &o.random_frequency, &spreading, &o.spread, &o.nd, &o.heading, &seed_o))
        return NULL;
    if (!strcmp(method, "equal")) o.method = OSOM_DISC_EQUAL;
    else if (!strcmp(method, "equal_energy")) o.method = OSOM_DISC_EQUAL_ENERGY;
    else if (!strcmp(method, "nodes")) o.method = OSOM_DISC_NODES;
    else {
        PyErr_Format(PyExc_ValueError, "discretisation = '%s' is unknown: allowed 'equal', 'equal_energy', 'nodes'", method);
        return NULL;
    }
    if (spreading_kind(spreading, &o.spreading)) return NULL;
    if (seed_o && parse_seed(seed_o, &o.seed)) return NULL;
    char err[OSOM_ERRLEN];
    long nc = osom_waves_count(&o, err);
    if (nc < 0) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    osom_spectrum sp;
    PyArrayObject *hold[2];
    if (parse_spectrum(spec, &sp, hold)) { Py_XDECREF(hold[0]); Py_XDECREF(hold[1]); return NULL; }
    npy_intp n = nc;
    PyObject *w = PyArray_SimpleNew(1, &n, NPY_DOUBLE), *a = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    PyObject *ph = PyArray_SimpleNew(1, &n, NPY_DOUBLE), *d = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    PyObject *res = NULL;
    if (w && a && ph && d) {
        int rc;
        Py_BEGIN_ALLOW_THREADS
        rc = osom_waves_discretise(&sp, &o, PyArray_DATA((PyArrayObject *)w), PyArray_DATA((PyArrayObject *)a),
                                   PyArray_DATA((PyArrayObject *)ph), PyArray_DATA((PyArrayObject *)d), err);
        Py_END_ALLOW_THREADS
        if (rc) PyErr_SetString(PyExc_ValueError, err);
        else res = Py_BuildValue("(OOOO)", w, a, ph, d);
    }
    Py_XDECREF(w); Py_XDECREF(a); Py_XDECREF(ph); Py_XDECREF(d);
    Py_XDECREF(hold[0]); Py_XDECREF(hold[1]);
    return res;
}

static PyObject *core_rng(PyObject *args, PyObject *kw, int raw)
{
    static char *kwlist[] = {"seed", "n", "jump", NULL};
    PyObject *seed_o;
    Py_ssize_t n;
    int jump = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "On|p", kwlist, &seed_o, &n, &jump)) return NULL;
    uint64_t seed;
    if (parse_seed(seed_o, &seed)) return NULL;
    if (n < 0 || n > 100000000) { PyErr_Format(PyExc_ValueError, "n = %zd is out of range: allowed [0, 1e8]", n); return NULL; }
    osom_rng r;
    osom_rng_seed(&r, seed);
    if (jump) osom_rng_jump(&r);
    npy_intp dn = n;
    PyObject *out = PyArray_SimpleNew(1, &dn, raw ? NPY_UINT64 : NPY_DOUBLE);
    if (!out) return NULL;
    if (raw) {
        npy_uint64 *v = PyArray_DATA((PyArrayObject *)out);
        for (Py_ssize_t i = 0; i < n; i++) v[i] = osom_rng_next(&r);
    } else {
        double *v = PyArray_DATA((PyArrayObject *)out);
        for (Py_ssize_t i = 0; i < n; i++) v[i] = osom_rng_uniform(&r);
    }
    return out;
}

static PyObject *core_rng_uniform(PyObject *self, PyObject *args, PyObject *kw) { (void)self; return core_rng(args, kw, 0); }
static PyObject *core_rng_raw(PyObject *self, PyObject *args, PyObject *kw) { (void)self; return core_rng(args, kw, 1); }

/* ---- WaveField: a built osom_sea ---------------------------------------------- */

typedef struct {
    PyObject_HEAD
    osom_sea *sea;
} WaveObject;

static int Wave_init(WaveObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"omega", "amplitude", "phase", "direction", "depth", "g", NULL};
    PyObject *o[4];
    double depth = INFINITY, g = OSOM_WAVE_G;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOOO|dd", kwlist, &o[0], &o[1], &o[2], &o[3], &depth, &g)) return -1;
    if (self->sea) { PyErr_SetString(PyExc_RuntimeError, "WaveField is already initialised"); return -1; }
    if (check_depth(depth)) return -1;
    static const char *names[4] = {"omega", "amplitude", "phase", "direction"};
    PyArrayObject *a[4] = {NULL, NULL, NULL, NULL};
    int rc = -1;
    for (int i = 0; i < 4; i++) {
        a[i] = finite_array(o[i], names[i], i < 2, 0.0);
        if (!a[i]) goto done;
        if (PyArray_NDIM(a[i]) != 1 || PyArray_SIZE(a[i]) != PyArray_SIZE(a[0])) {
            PyErr_Format(PyExc_ValueError, "omega, amplitude, phase and direction must be 1-d arrays of one length; "
                         "%s has shape of size %zd, omega %zd", names[i], (Py_ssize_t)PyArray_SIZE(a[i]),
                         (Py_ssize_t)PyArray_SIZE(a[0]));
            goto done;
        }
    }
    if (PyArray_SIZE(a[0]) < 1 || PyArray_SIZE(a[0]) > 100000000) {
        PyErr_Format(PyExc_ValueError, "a sea needs 1 to 1e8 components, got %zd", (Py_ssize_t)PyArray_SIZE(a[0]));
        goto done;
    }
    char err[OSOM_ERRLEN];
    self->sea = osom_sea_new((int)PyArray_SIZE(a[0]), PyArray_DATA(a[0]), PyArray_DATA(a[1]), PyArray_DATA(a[2]),
                             PyArray_DATA(a[3]), depth, g, err);
    if (!self->sea) PyErr_SetString(strstr(err, "memory") ? PyExc_MemoryError : PyExc_ValueError, err);
    else rc = 0;
done:
    for (int i = 0; i < 4; i++) Py_XDECREF(a[i]);
    return rc;
}

static void Wave_dealloc(WaveObject *self)
{
    osom_sea_free(self->sea);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int wave_ready(WaveObject *w)
{
    if (!w->sea) { PyErr_SetString(PyExc_RuntimeError, "WaveField is not initialised"); return 0; }
    return 1;
}

/* elevation (z == NULL) or pressure at points of equal size, each its own t */
static PyObject *wave_eval(WaveObject *self, PyObject **o, int np, double rho)
{
    static const char *names[4] = {"x", "y", "z", "t"};
    static const char *names3[3] = {"x", "y", "t"};
    PyArrayObject *a[4] = {NULL, NULL, NULL, NULL};
    PyArrayObject *out = NULL;
    for (int i = 0; i < np; i++) {
        const char *nm = np == 4 ? names[i] : names3[i];
        a[i] = finite_array(o[i], nm, 0, 0);
        if (!a[i]) goto done;
        if (PyArray_SIZE(a[i]) != PyArray_SIZE(a[0])) {
            PyErr_Format(PyExc_ValueError, "%s has %zd points, x has %zd: pass arrays of one size (osom.waves broadcasts)",
                         nm, (Py_ssize_t)PyArray_SIZE(a[i]), (Py_ssize_t)PyArray_SIZE(a[0]));
            goto done;
        }
    }
    out = like(a[0]);
    if (!out) goto done;
    {
        const osom_sea *s = self->sea;
        long n = (long)PyArray_SIZE(a[0]);
        const double *x = PyArray_DATA(a[0]), *y = PyArray_DATA(a[1]);
        const double *z = np == 4 ? PyArray_DATA(a[2]) : NULL, *t = PyArray_DATA(a[np - 1]);
        double *r = PyArray_DATA(out);
        Py_BEGIN_ALLOW_THREADS
        if (np == 4) osom_sea_eval_points(s, n, x, y, z, t, rho, NULL, r);
        else osom_sea_eval_points(s, n, x, y, NULL, t, 0.0, r, NULL);
        Py_END_ALLOW_THREADS
    }
done:
    for (int i = 0; i < 4; i++) Py_XDECREF(a[i]);
    return (PyObject *)out;
}

static PyObject *Wave_elevation(WaveObject *self, PyObject *args)
{
    PyObject *o[3];
    if (!PyArg_ParseTuple(args, "OOO", &o[0], &o[1], &o[2])) return NULL;
    if (!wave_ready(self)) return NULL;
    return wave_eval(self, o, 3, 0.0);
}

static PyObject *Wave_pressure(WaveObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"x", "y", "z", "t", "rho", NULL};
    PyObject *o[4];
    double rho = 1025.0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOOO|d", kwlist, &o[0], &o[1], &o[2], &o[3], &rho)) return NULL;
    if (!wave_ready(self)) return NULL;
    if (!(rho > 0) || !isfinite(rho)) { osom_py_value_error("rho = %g is out of range: allowed (0, inf) kg/m^3", rho); return NULL; }
    return wave_eval(self, o, 4, rho);
}

/* grid(t, x0, dx, nx, y0, dy, ny) -> eta (ny, nx): osom_sea_elevation_grid, the sum
 * a live run's carpet takes (sea_grid), bit for bit                                 */
static PyObject *Wave_grid(WaveObject *self, PyObject *args)
{
    double t, x0, dx, y0, dy;
    int nx, ny;
    if (!PyArg_ParseTuple(args, "dddiddi", &t, &x0, &dx, &nx, &y0, &dy, &ny) || !wave_ready(self)) return NULL;
    PyArrayObject *eta = osom_py_grid_new("grid", nx, ny);
    if (!eta) return NULL;
    double *e = PyArray_DATA(eta);
    Py_BEGIN_ALLOW_THREADS
    osom_sea_elevation_grid(self->sea, t, x0, dx, nx, y0, dy, ny, e);
    Py_END_ALLOW_THREADS
    return (PyObject *)eta;
}

static PyObject *Wave_m0(WaveObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!wave_ready(self)) return NULL;
    return PyFloat_FromDouble(osom_sea_m0(self->sea));
}

static PyObject *Wave_get(WaveObject *self, void *which)
{
    if (!wave_ready(self)) return NULL;
    const osom_sea *s = self->sea;
    switch ((int)(intptr_t)which) {
    case 0: return osom_py_vector(s->k, s->n);
    case 1: return PyLong_FromLong(s->n);
    case 2: return PyFloat_FromDouble(s->depth);
    default: return PyFloat_FromDouble(s->g);
    }
}

static PyMethodDef Wave_methods[] = {
    {"elevation", (PyCFunction)Wave_elevation, METH_VARARGS, "elevation(x, y, t) -> eta (m), arrays of one size"},
    {"pressure", (PyCFunction)(void (*)(void))Wave_pressure, METH_VARARGS | METH_KEYWORDS,
     "pressure(x, y, z, t, rho=1025) -> linear dynamic pressure (Pa), z down, arrays of one size"},
    {"m0", (PyCFunction)Wave_m0, METH_NOARGS, "sum a^2/2 of the components (m^2)"},
    {"grid", (PyCFunction)Wave_grid, METH_VARARGS,
     "grid(t, x0, dx, nx, y0, dy, ny) -> eta (ny, nx): the elevation on x_i = x0 + i dx, y_j = y0 + j dy"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Wave_getset[] = {
    {"k", (getter)Wave_get, NULL, "wave numbers (rad/m), copy", (void *)0},
    {"n", (getter)Wave_get, NULL, "number of components", (void *)1},
    {"depth", (getter)Wave_get, NULL, "water depth (m), inf = deep", (void *)2},
    {"g", (getter)Wave_get, NULL, "gravity (m/s^2)", (void *)3},
    {NULL, NULL, NULL, NULL, NULL},
};

PyTypeObject osom_py_wave_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "osom._core.WaveField",
    .tp_basicsize = sizeof(WaveObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "WaveField(omega, amplitude, phase, direction, depth=inf, g=9.81): a built sea (waves.h osom_sea)",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Wave_init,
    .tp_dealloc = (destructor)Wave_dealloc,
    .tp_methods = Wave_methods,
    .tp_getset = Wave_getset,
};

/* the module's wave functions (module.c adds them) */
PyMethodDef osom_py_wave_methods[] = {
    {"jonswap", (PyCFunction)(void (*)(void))core_jonswap, METH_VARARGS | METH_KEYWORDS,
     "jonswap(omega, hs, tp, gamma=3.3) -> S(omega), DNV-RP-C205 (m^2 s/rad)"},
    {"spectrum", core_spectrum, METH_VARARGS, "spectrum(spec, omega) -> S(omega); spec ('jonswap', hs, tp, gamma) or ('table', w, S)"},
    {"spectrum_moment", (PyCFunction)(void (*)(void))core_spectrum_moment, METH_VARARGS | METH_KEYWORDS,
     "spectrum_moment(spec, w_lo, w_hi, order=0) -> int w^order S dw over the band"},
    {"spreading", core_spreading, METH_VARARGS, "spreading(kind, s_or_n, dtheta) -> D(dtheta), normalised"},
    {"wave_number", (PyCFunction)(void (*)(void))core_wave_number, METH_VARARGS | METH_KEYWORDS,
     "wave_number(omega, depth=inf, g=9.81) -> k (rad/m)"},
    {"discretise", (PyCFunction)(void (*)(void))core_discretise, METH_VARARGS | METH_KEYWORDS,
     "discretise(spec, method, nw, w_lo, w_hi, random_frequency, spreading, spread, nd, heading, seed=0) "
     "-> (omega, amplitude, phase, direction)"},
    {"rng_uniform", (PyCFunction)(void (*)(void))core_rng_uniform, METH_VARARGS | METH_KEYWORDS,
     "rng_uniform(seed, n, jump=False) -> n uniforms in [0, 1) from osom's generator"},
    {"rng_raw", (PyCFunction)(void (*)(void))core_rng_raw, METH_VARARGS | METH_KEYWORDS,
     "rng_raw(seed, n, jump=False) -> n raw 64-bit outputs (uint64) of osom's generator"},
    {NULL, NULL, 0, NULL},
};
