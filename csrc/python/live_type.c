/* live_type.c - the Live type of the extension: a paced run (core/live.h) of a
 * Simulator, which it holds claimed from start to stop, so every other call
 * on the Simulator raises RuntimeError meanwhile.  Its methods only move
 * inputs and frames; the solver's thread never takes the GIL.             */
#include "pyosom.h"

#include <math.h>
#include <string.h>
#include "core/live.h"
#include "export/scene.h"

typedef struct {
    PyObject_HEAD
    SimObject *sim;        /* claimed while live is not NULL and not stopped */
    osom_live *live;
    osom_scene *scene;     /* the recording's VTF, or NULL */
    int stopped;
} LiveObject;

/* the scene's frame callback, from the live thread */
static int live_scene_frame(void *ctx, osom_data *d, double t, const double *y, char *err)
{
    return osom_scene_frame((osom_scene *)ctx, d, t, y, err, OSOM_ERRLEN);
}

static int Live_init(LiveObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"sim", "speed", "fps", "signals", "queue", "t_end", "paused", "csv", "csv_head",
                             "frames", "frames_head", "vtf", "sea", "sea_head", NULL};
    PyObject *sim, *sigs;
    double speed, fps, t_end;
    int queue, paused;
    const char *csv = NULL, *csv_head = "", *frames = NULL, *frames_head = "", *vtf = NULL, *sea = NULL, *sea_head = "";
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!ddOidp|zzzzzzz", kwlist, &osom_py_sim_type, &sim, &speed, &fps, &sigs,
                                     &queue, &t_end, &paused, &csv, &csv_head, &frames, &frames_head, &vtf, &sea,
                                     &sea_head))
        return -1;
    if (!csv_head) csv_head = "";
    if (!frames_head) frames_head = "";
    if (!sea_head) sea_head = "";
    if (self->sim) { PyErr_SetString(PyExc_RuntimeError, "Live is already initialised"); return -1; }
    SimObject *s = (SimObject *)sim;
    PyObject *seq = PySequence_Fast(sigs, "signals must be a sequence of signal indices");
    if (!seq) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    int *idx = PyMem_Malloc(((size_t)n + 1) * sizeof(int));
    if (!idx) { Py_DECREF(seq); PyErr_NoMemory(); return -1; }
    for (Py_ssize_t i = 0; i < n; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(seq, i));
        if (v == -1 && PyErr_Occurred()) { PyMem_Free(idx); Py_DECREF(seq); return -1; }
        idx[i] = (int)v;
    }
    Py_DECREF(seq);
    if (!osom_py_sim_claim(s)) { PyMem_Free(idx); return -1; }
    osom_live_opts o = {speed, fps, t_end, queue, (int)n, idx, paused, csv, csv_head, frames, frames_head, NULL, NULL,
                        sea, sea_head};
    char err[OSOM_ERRLEN] = "";
    osom_scene *scene = NULL;
    if (vtf) {
        /* the recording's scene: run(vtf=...)'s export, its first frame at the start */
        osom_scene_opts so;
        osom_scene_defaults(&so);
        so.vtf = vtf;
        so.inline_frames = 1;      /* the carpet reads the sea, which set_sea changes between frames */
        char e[OSOM_ERRLEN] = "";
        scene = osom_scene_open(s->d, osom_data_time(s->d), osom_data_state(s->d), &so, e, sizeof e);
        if (!scene || osom_scene_frame(scene, s->d, osom_data_time(s->d), osom_data_state(s->d), e, sizeof e)) {
            osom_scene_close(scene, NULL, NULL, 0);
            PyMem_Free(idx);
            s->busy = 0;
            PyErr_Format(PyExc_ValueError, "record: %s", e);
            return -1;
        }
        o.on_frame = live_scene_frame;
        o.frame_ctx = scene;
    }
    osom_live *L = osom_live_start(s->d, &o, err);
    PyMem_Free(idx);
    if (!L) {
        osom_scene_close(scene, NULL, NULL, 0);
        s->busy = 0;
        PyErr_SetString(PyExc_ValueError, err);
        return -1;
    }
    self->scene = scene;
    Py_INCREF(sim);
    self->sim = s;
    self->live = L;
    return 0;
}

static int live_ok(LiveObject *self)
{
    if (!self->live) { PyErr_SetString(PyExc_RuntimeError, "Live is not initialised"); return 0; }
    return 1;
}

/* stop and join (GIL released), release the Simulator; idempotent */
static int live_halt(LiveObject *self, char *err)
{
    int rc, crc = 0;
    char cerr[OSOM_ERRLEN] = "";
    Py_BEGIN_ALLOW_THREADS
    rc = osom_live_stop(self->live, err);
    if (self->scene) crc = osom_scene_close(self->scene, NULL, cerr, sizeof cerr);
    Py_END_ALLOW_THREADS
    self->scene = NULL;
    if (crc && !rc) {
        if (err) snprintf(err, OSOM_ERRLEN, "recording: %.1000s", cerr);
        rc = -1;
    }
    if (!self->stopped) { self->stopped = 1; self->sim->busy = 0; }
    return rc;
}

static void Live_dealloc(LiveObject *self)
{
    if (self->live) {
        live_halt(self, NULL);
        osom_live_free(self->live);
    }
    Py_XDECREF(self->sim);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *Live_set(LiveObject *self, PyObject *args, int rate)
{
    int i; double v;
    if (!live_ok(self) || !PyArg_ParseTuple(args, "id", &i, &v)) return NULL;
    if (i < 0 || i >= self->sim->m->ninput) { PyErr_Format(PyExc_ValueError, "input index %d out of range", i); return NULL; }
    char err[OSOM_ERRLEN];
    if (!rate && osom_model_input_check(self->sim->m, i, v, err)) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    if (rate && !isfinite(v)) { osom_py_value_error("input %s rate = %g is not finite", osom_model_input_name(self->sim->m, i), v); return NULL; }
    int held = rate ? osom_live_set_rate(self->live, i, v) : osom_live_set_input(self->live, i, v);
    return PyBool_FromLong(!held);
}

/* a sequence of ints into a new PyMem array (n of them); NULL with an exception */
static int *int_list(PyObject *o, Py_ssize_t *n)
{
    PyObject *seq = PySequence_Fast(o, "expected a sequence of indices");
    if (!seq) return NULL;
    *n = PySequence_Fast_GET_SIZE(seq);
    int *v = PyMem_Malloc(((size_t)*n + 1) * sizeof(int));
    if (!v) { Py_DECREF(seq); PyErr_NoMemory(); return NULL; }
    for (Py_ssize_t i = 0; i < *n; i++) {
        long x = PyLong_AsLong(PySequence_Fast_GET_ITEM(seq, i));
        if (x == -1 && PyErr_Occurred()) { PyMem_Free(v); Py_DECREF(seq); return NULL; }
        v[i] = (int)x;
    }
    Py_DECREF(seq);
    return v;
}

/* estop(on, hold, zero, follow): core/live.h's osom_live_estop, follow flat triples */
static PyObject *Live_estop(LiveObject *self, PyObject *args)
{
    int on;
    PyObject *ho, *zo, *fo;
    if (!live_ok(self) || !PyArg_ParseTuple(args, "pOOO", &on, &ho, &zo, &fo)) return NULL;
    Py_ssize_t nh, nz, nf;
    int *h = int_list(ho, &nh), *z = h ? int_list(zo, &nz) : NULL, *f = z ? int_list(fo, &nf) : NULL;
    int rc = f && nf % 3 == 0 ? osom_live_estop(self->live, on, (int)nh, h, (int)nz, z, (int)(nf / 3), f) : -1;
    PyMem_Free(h); PyMem_Free(z); PyMem_Free(f);
    if (rc && !PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, "estop: an index is out of range");
    if (rc) return NULL;
    Py_RETURN_NONE;
}

/* set_sea(amplitude, direction, ramp): core/live.h's osom_live_set_sea */
static PyObject *Live_set_sea(LiveObject *self, PyObject *args)
{
    PyObject *ao, *doo;
    double ramp;
    if (!live_ok(self) || !PyArg_ParseTuple(args, "OOd", &ao, &doo, &ramp)) return NULL;
    int n = osom_live_sea_size(self->live);
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(ao, NPY_DOUBLE, 1, 1, NPY_ARRAY_IN_ARRAY);
    PyArrayObject *d = a ? (PyArrayObject *)PyArray_FROMANY(doo, NPY_DOUBLE, 1, 1, NPY_ARRAY_IN_ARRAY) : NULL;
    char err[OSOM_ERRLEN] = "";
    int rc = -1;
    if (d && (PyArray_SIZE(a) != n || PyArray_SIZE(d) != n))
        snprintf(err, sizeof err, "set_sea: %d amplitudes and directions needed (the sea's components)", n);
    else if (d)
        rc = osom_live_set_sea(self->live, PyArray_DATA(a), PyArray_DATA(d), ramp, err);
    Py_XDECREF(a); Py_XDECREF(d);
    if (rc && !PyErr_Occurred()) PyErr_SetString(PyExc_ValueError, err);
    if (rc) return NULL;
    Py_RETURN_NONE;
}

/* sea_grid(t, x0, dx, nx, y0, dy, ny) -> eta (ny, nx): core/live.h's
 * osom_live_sea_grid (the run's sea as it stands), None without a sea   */
static PyObject *Live_sea_grid(LiveObject *self, PyObject *args)
{
    double t, x0, dx, y0, dy;
    int nx, ny;
    if (!live_ok(self) || !PyArg_ParseTuple(args, "dddiddi", &t, &x0, &dx, &nx, &y0, &dy, &ny)) return NULL;
    PyArrayObject *eta = osom_py_grid_new("sea_grid", nx, ny);
    if (!eta) return NULL;
    if (!osom_live_sea_size(self->live)) { Py_DECREF(eta); Py_RETURN_NONE; }
    double *e = PyArray_DATA(eta);
    Py_BEGIN_ALLOW_THREADS
    osom_live_sea_grid(self->live, t, x0, dx, nx, y0, dy, ny, e);
    Py_END_ALLOW_THREADS
    return (PyObject *)eta;
}
static PyObject *Live_set_input(LiveObject *self, PyObject *args) { return Live_set(self, args, 0); }
static PyObject *Live_set_rate(LiveObject *self, PyObject *args) { return Live_set(self, args, 1); }

/* pause, resume and step: one call of the paced run each */
#define LIVE_CTL(name, fn)                                                  \
    static PyObject *name(LiveObject *self, PyObject *noargs)              \
    {                                                                       \
        (void)noargs;                                                       \
        if (!live_ok(self)) return NULL;                                    \
        fn(self->live);                                                     \
        Py_RETURN_NONE;                                                     \
    }
LIVE_CTL(Live_pause, osom_live_pause)
LIVE_CTL(Live_resume, osom_live_resume)
LIVE_CTL(Live_step, osom_live_step)
#undef LIVE_CTL

/* pop() -> (n, frame size) array of the queued frames, oldest first */
static PyObject *Live_pop(LiveObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!live_ok(self)) return NULL;
    osom_live_stats st;
    osom_live_stats_get(self->live, &st);
    int fs = osom_live_frame_size(self->live), cap = 256;
    npy_intp dims[2] = {cap, fs};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!a) return NULL;
    int n = osom_live_pop(self->live, PyArray_DATA(a), cap);
    PyObject *stop = PyLong_FromLong(n);
    PyObject *sl = stop ? PySlice_New(Py_None, stop, Py_None) : NULL;
    Py_XDECREF(stop);
    PyObject *r = sl ? PyObject_GetItem((PyObject *)a, sl) : NULL;
    Py_XDECREF(sl);
    Py_DECREF(a);
    return r;
}

/* latest() -> the latest frame (1-d array) or None */
static PyObject *Live_latest(LiveObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!live_ok(self)) return NULL;
    npy_intp dims[1] = {osom_live_frame_size(self->live)};
    PyArrayObject *a = (PyArrayObject *)PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    if (!a) return NULL;
    if (!osom_live_latest(self->live, PyArray_DATA(a))) { Py_DECREF(a); Py_RETURN_NONE; }
    return (PyObject *)a;
}

/* wait(seen, timeout) -> frames published so far (GIL released while waiting) */
static PyObject *Live_wait(LiveObject *self, PyObject *args)
{
    long seen, n; double timeout;
    if (!live_ok(self) || !PyArg_ParseTuple(args, "ld", &seen, &timeout)) return NULL;
    if (!(timeout >= 0 && timeout <= 3600)) { osom_py_value_error("timeout = %g is out of range: allowed [0, 3600] s", timeout); return NULL; }
    Py_BEGIN_ALLOW_THREADS
    n = osom_live_wait(self->live, seen, timeout);
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(n);
}

static PyObject *Live_stats(LiveObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!live_ok(self)) return NULL;
    osom_live_stats s;
    osom_live_stats_get(self->live, &s);
    return Py_BuildValue("{s:l,s:l,s:l,s:d,s:d,s:d,s:O,s:O,s:O,s:O}", "frames", s.frames, "dropped", s.dropped,
                         "late", s.late, "lag_min", s.frames ? s.lag_min : NAN, "lag_max", s.frames ? s.lag_max : NAN,
                         "t", s.t, "running", s.running ? Py_True : Py_False, "paused", s.paused ? Py_True : Py_False,
                         "estop", s.estop ? Py_True : Py_False, "sea_ramp", s.sea_ramp ? Py_True : Py_False);
}

/* stop() -> (records, lags, solver error or None, solver stats): halts within
 * the solver step under way, joins the thread and releases the Simulator */
static PyObject *Live_stop(LiveObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!live_ok(self)) return NULL;
    char err[OSOM_ERRLEN] = "";
    int rc = live_halt(self, err);
    long nr, nl;
    const double *rows = osom_live_rows(self->live, &nr), *lags = osom_live_lags(self->live, &nl);
    npy_intp dims[2] = {nr, 1 + self->sim->m->nstate + self->sim->m->nsignal};
    PyArrayObject *rec = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!rec) return NULL;
    memcpy(PyArray_DATA(rec), rows, (size_t)nr * dims[1] * sizeof(double));
    PyObject *lg = osom_py_vector(lags, nl);
    PyObject *e = rc ? PyUnicode_FromString(err) : (Py_INCREF(Py_None), Py_None);
    return Py_BuildValue("(NNNN)", rec, lg, e, osom_py_sim_stats(self->sim, NULL));
}

static PyObject *Live_get_running(LiveObject *self, void *c)
{
    (void)c;
    if (!self->live || self->stopped) Py_RETURN_FALSE;
    osom_live_stats s;
    osom_live_stats_get(self->live, &s);
    return PyBool_FromLong(s.running);
}

static PyMethodDef Live_methods[] = {
    {"set_input", (PyCFunction)Live_set_input, METH_VARARGS, "set_input(index, value): at the next frame; False when the e-stop holds it"},
    {"set_rate", (PyCFunction)Live_set_rate, METH_VARARGS, "set_rate(index, rate): the input moves by rate per second"},
    {"estop", (PyCFunction)Live_estop, METH_VARARGS, "estop(on, hold, zero, follow): the emergency stop"},
    {"set_sea", (PyCFunction)Live_set_sea, METH_VARARGS, "set_sea(amplitude, direction, ramp): the sea ramped to these"},
    {"sea_grid", (PyCFunction)Live_sea_grid, METH_VARARGS,
     "sea_grid(t, x0, dx, nx, y0, dy, ny) -> the run's wave elevation (ny, nx) on the grid now, or None"},
    {"pause", (PyCFunction)Live_pause, METH_NOARGS, "pause the run (simulated time stops)"},
    {"resume", (PyCFunction)Live_resume, METH_NOARGS, "resume, in step with the wall clock from now"},
    {"step", (PyCFunction)Live_step, METH_NOARGS, "paused: compute one frame"},
    {"pop", (PyCFunction)Live_pop, METH_NOARGS, "the queued frames, (n, 2 + 12 nbody + nsig): t, lag, poses, signals"},
    {"latest", (PyCFunction)Live_latest, METH_NOARGS, "the latest frame or None"},
    {"wait", (PyCFunction)Live_wait, METH_VARARGS, "wait(seen, timeout) -> frames so far, once more than seen"},
    {"stats", (PyCFunction)Live_stats, METH_NOARGS, "frames, dropped, late, lag_min, lag_max, t, running, paused"},
    {"stop", (PyCFunction)Live_stop, METH_NOARGS, "stop -> (records, lags, error or None, solver stats)"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Live_getset[] = {
    {"running", (getter)Live_get_running, NULL, "True while the paced run goes", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

PyTypeObject osom_py_live_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "osom._core.Live",
    .tp_basicsize = sizeof(LiveObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Live(sim, speed, fps, signals, queue, t_end, paused): a paced run of a Simulator",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Live_init,
    .tp_dealloc = (destructor)Live_dealloc,
    .tp_methods = Live_methods,
    .tp_getset = Live_getset,
};
