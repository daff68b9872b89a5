/* module.c - the CPython extension osom._core.
 *
 * _core.component_types()   -> the name table of every component type
 * _core.Simulator(nodes, components, fluid)
 *     .run(t_end, dt_out)   -> (records, error or None, t_fail)
 *     .rhs(t, y), .signals(t, y), .state, .t, .set_state(t, y),
 *     .set_input(name, v), .get_input(name), .set_solver(...), .stats()
 * Bad input raises ValueError naming the parameter and its allowed range.
 * The GIL is released only around the pure-C integration loop.            */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <string.h>
#include <stdarg.h>
#include <stdio.h>
#include <math.h>

#include <sundials/sundials_config.h>
#include "sim.h"
#include "sim_internal.h"

typedef struct {
    PyObject_HEAD
    osom_model *m;
    osom_data  *d;
    int         busy;
} SimObject;

/* ValueError with printf formatting (PyErr_Format has no %g) */
static void value_error(const char *fmt, ...)
{
    char buf[OSOM_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    PyErr_SetString(PyExc_ValueError, buf);
}

static PyObject *list_of_specs(const osom_var_spec *v, int n)
{
    PyObject *l = PyList_New(n);
    if (!l) return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *t = Py_BuildValue("(ssd)", v[i].name, v[i].unit, v[i].scale);
        if (!t) { Py_DECREF(l); return NULL; }
        PyList_SET_ITEM(l, i, t);
    }
    return l;
}

static PyObject *core_component_types(PyObject *self, PyObject *noargs)
{
    (void)self; (void)noargs;
    PyObject *out = PyDict_New();
    if (!out) return NULL;
    for (int k = 0; k < osom_n_comp_types; k++) {
        const osom_comp_type *T = osom_comp_types[k];
        PyObject *ports = PyList_New(T->nports), *params = PyList_New(T->np);
        PyObject *states = NULL, *signals = NULL, *outs = NULL, *inputs = NULL, *d = NULL;
        if (!ports || !params) goto fail;
        for (int i = 0; i < T->nports; i++) {
            PyObject *pn = PyUnicode_FromString(T->ports[i]);
            if (!pn) goto fail;
            PyList_SET_ITEM(ports, i, pn);
        }
        for (int i = 0; i < T->np; i++) {
            const osom_param_spec *p = &T->params[i];
            PyObject *t = Py_BuildValue("{s:s,s:s,s:d,s:d,s:d,s:O,s:i,s:s}", "name", p->name, "unit", p->unit,
                                        "default", p->def, "lo", p->lo, "hi", p->hi,
                                        "lo_open", p->lo_open ? Py_True : Py_False, "len", p->len, "doc", p->doc);
            if (!t) goto fail;
            PyList_SET_ITEM(params, i, t);
        }
        states = list_of_specs(T->states, T->nx);
        signals = list_of_specs(T->signals, T->nsig);
        outs = list_of_specs(T->outs, T->nout);
        inputs = list_of_specs(T->inputs, T->nu);
        if (!states || !signals || !outs || !inputs) goto fail;
        d = Py_BuildValue("{s:s,s:O,s:O,s:O,s:O,s:O,s:O,s:i,s:i,s:z}", "doc", T->doc, "ports", ports,
                          "params", params, "states", states, "signals", signals, "outputs", outs,
                          "inputs", inputs, "min_links", T->min_links, "max_links", T->max_links,
                          "link_out", T->link_out);
        if (!d || PyDict_SetItemString(out, T->name, d)) goto fail;
        Py_DECREF(d); Py_DECREF(ports); Py_DECREF(params); Py_DECREF(states);
        Py_DECREF(signals); Py_DECREF(outs); Py_DECREF(inputs);
        continue;
    fail:
        Py_XDECREF(d); Py_XDECREF(ports); Py_XDECREF(params); Py_XDECREF(states);
        Py_XDECREF(signals); Py_XDECREF(outs); Py_XDECREF(inputs);
        Py_DECREF(out);
        return NULL;
    }
    return out;
}

/* read a float or a sequence of floats into vals; returns count or -1 */
static int read_values(PyObject *o, double *vals, int max, const char *what)
{
    /* any number, NumPy scalars included (they are not sequences) */
    if (PyFloat_Check(o) || PyLong_Check(o) || (PyNumber_Check(o) && !PySequence_Check(o))) {
        vals[0] = PyFloat_AsDouble(o);
        if (PyErr_Occurred()) {
            PyErr_Clear();
            value_error("%s must be a number or a sequence of numbers, not %s", what, Py_TYPE(o)->tp_name);
            return -1;
        }
        return 1;
    }
    PyObject *seq = PySequence_Fast(o, "");
    if (!seq) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s must be a number or a sequence of numbers, not %s", what, Py_TYPE(o)->tp_name);
        return -1;
    }
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    if (n > max) {
        Py_DECREF(seq);
        PyErr_Format(PyExc_ValueError, "%s takes at most %d numbers, got %zd", what, max, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        vals[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        if (PyErr_Occurred()) {
            Py_DECREF(seq);
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "%s entry %zd is not a number", what, i);
            return -1;
        }
    }
    Py_DECREF(seq);
    return (int)n;
}

static int read_int_list(PyObject *o, int *out, int max, const char *what, const char *name)
{
    PyObject *seq = PySequence_Fast(o, "");
    if (!seq) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "component '%s': %s must be a sequence of indices", name, what);
        return -1;
    }
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    if (n > max) {
        Py_DECREF(seq);
        PyErr_Format(PyExc_ValueError, "component '%s': at most %d %s, got %zd", name, max, what, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(seq, i));
        if (v == -1 && PyErr_Occurred()) {
            Py_DECREF(seq);
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "component '%s': %s entry %zd is not an integer", name, what, i);
            return -1;
        }
        out[i] = (int)v;
    }
    Py_DECREF(seq);
    return (int)n;
}

static int build_model(SimObject *s, PyObject *nodes, PyObject *comps, PyObject *fluid)
{
    char err[OSOM_ERRLEN];
    s->m = osom_model_new();
    if (!s->m) { PyErr_NoMemory(); return -1; }
    if (fluid && fluid != Py_None) {
        if (!PyDict_Check(fluid)) { PyErr_SetString(PyExc_TypeError, "fluid must be a dict"); return -1; }
        PyObject *k, *v;
        Py_ssize_t pos = 0;
        while (PyDict_Next(fluid, &pos, &k, &v)) {
            const char *key = PyUnicode_AsUTF8(k);
            if (!key) return -1;
            double x = PyFloat_AsDouble(v);
            if (PyErr_Occurred()) {
                PyErr_Clear();
                PyErr_Format(PyExc_ValueError, "fluid.%s must be a number", key);
                return -1;
            }
            if (osom_model_set_fluid(s->m, key, x, err)) { PyErr_SetString(PyExc_ValueError, err); return -1; }
        }
    }
    PyObject *seq = PySequence_Fast(nodes, "nodes must be a sequence of (name, tank, volume, p0)");
    if (!seq) return -1;
    for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(seq); i++) {
        const char *name; int tank; double vol, p0;
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, i), "spdd", &name, &tank, &vol, &p0)) {
            Py_DECREF(seq); return -1;
        }
        if (osom_model_add_node(s->m, name, tank, vol, p0, err) < 0) {
            Py_DECREF(seq); PyErr_SetString(PyExc_ValueError, err); return -1;
        }
    }
    Py_DECREF(seq);
    seq = PySequence_Fast(comps, "components must be a sequence of (type, name, ports, links, params, init)");
    if (!seq) return -1;
    for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(seq); i++) {
        const char *type, *name;
        PyObject *ports, *links, *params, *init;
        int pv[OSOM_MAX_PORTS + 1], lv[OSOM_MAX_LINKS + 1];
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(seq, i), "ssOOO!O!", &type, &name, &ports, &links,
                              &PyDict_Type, &params, &PyDict_Type, &init))
            goto fail;
        int np = read_int_list(ports, pv, OSOM_MAX_PORTS, "ports", name);
        int nl = read_int_list(links, lv, OSOM_MAX_LINKS, "links", name);
        if (np < 0 || nl < 0) goto fail;
        int c = osom_model_add_comp(s->m, type, name, pv, np, lv, nl, err);
        if (c < 0) { PyErr_SetString(PyExc_ValueError, err); goto fail; }
        PyObject *k, *v;
        Py_ssize_t pos = 0;
        while (PyDict_Next(params, &pos, &k, &v)) {
            const char *key = PyUnicode_AsUTF8(k);
            if (!key) goto fail;
            double vals[OSOM_MAX_ARRAY];
            char what[160];
            snprintf(what, sizeof what, "%s.%s", name, key);
            int n = read_values(v, vals, OSOM_MAX_ARRAY, what);
            if (n < 0) goto fail;
            if (osom_model_set_param(s->m, c, key, vals, n, err)) { PyErr_SetString(PyExc_ValueError, err); goto fail; }
        }
        pos = 0;
        while (PyDict_Next(init, &pos, &k, &v)) {
            const char *key = PyUnicode_AsUTF8(k);
            if (!key) goto fail;
            double x = PyFloat_AsDouble(v);
            if (PyErr_Occurred()) goto fail;
            if (osom_model_set_init(s->m, c, key, x, err)) { PyErr_SetString(PyExc_ValueError, err); goto fail; }
        }
    }
    Py_DECREF(seq);
    if (osom_model_finalize(s->m, err)) { PyErr_SetString(PyExc_ValueError, err); return -1; }
    s->d = osom_data_new(s->m, err);
    if (!s->d) { PyErr_SetString(PyExc_MemoryError, err); return -1; }
    return 0;
fail:
    Py_DECREF(seq);
    return -1;
}

static int Sim_init(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"nodes", "components", "fluid", NULL};
    PyObject *nodes, *comps, *fluid = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|O", kwlist, &nodes, &comps, &fluid)) return -1;
    if (self->m) {
        PyErr_SetString(PyExc_RuntimeError, "Simulator is already initialised");
        return -1;
    }
    if (build_model(self, nodes, comps, fluid)) {
        osom_data_free(self->d); self->d = NULL;
        osom_model_free(self->m); self->m = NULL;
        return -1;
    }
    return 0;
}

static void Sim_dealloc(SimObject *self)
{
    osom_data_free(self->d);
    osom_model_free(self->m);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int ready(SimObject *s)
{
    if (!s->m || !s->d) { PyErr_SetString(PyExc_RuntimeError, "Simulator is not initialised"); return 0; }
    if (s->busy) { PyErr_SetString(PyExc_RuntimeError, "Simulator is running in another thread"); return 0; }
    return 1;
}

static PyObject *names_tuple(const osom_model *m, int n, const char *(*get)(const osom_model *, int))
{
    PyObject *t = PyTuple_New(n);
    if (!t) return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *u = PyUnicode_FromString(get(m, i));
        if (!u) { Py_DECREF(t); return NULL; }
        PyTuple_SET_ITEM(t, i, u);
    }
    return t;
}

static PyObject *Sim_names(SimObject *self, void *which)
{
    if (!ready(self)) return NULL;
    switch ((int)(intptr_t)which) {
    case 0: return names_tuple(self->m, self->m->nstate, osom_model_state_name);
    case 1: return names_tuple(self->m, self->m->nstate, osom_model_state_unit);
    case 2: return names_tuple(self->m, self->m->nsignal, osom_model_signal_name);
    case 3: return names_tuple(self->m, self->m->nsignal, osom_model_signal_unit);
    default: return names_tuple(self->m, self->m->ninput, osom_model_input_name);
    }
}

static PyObject *vec(const double *v, npy_intp n)
{
    PyObject *a = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (a && n) memcpy(PyArray_DATA((PyArrayObject *)a), v, (size_t)n * sizeof(double));
    return a;
}

static PyObject *Sim_get_state(SimObject *self, void *c)
{
    (void)c;
    if (!ready(self)) return NULL;
    return vec(osom_data_state(self->d), self->m->nstate);
}

static PyObject *Sim_get_t(SimObject *self, void *c)
{
    (void)c;
    if (!ready(self)) return NULL;
    return PyFloat_FromDouble(osom_data_time(self->d));
}

static PyObject *Sim_initial_state(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!ready(self)) return NULL;
    return vec(self->m->y0, self->m->nstate);
}

static PyObject *Sim_state_scale(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!ready(self)) return NULL;
    return vec(self->m->state_scale, self->m->nstate);
}

/* y as a contiguous double vector of length nstate, finite */
static PyArrayObject *state_arg(SimObject *self, PyObject *o)
{
    PyArrayObject *y = (PyArrayObject *)PyArray_FROM_OTF(o, NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (!y) return NULL;
    if (PyArray_NDIM(y) != 1 || PyArray_DIM(y, 0) != self->m->nstate) {
        PyErr_Format(PyExc_ValueError, "state must have shape (%d,), got a %d-d array of size %zd",
                     self->m->nstate, PyArray_NDIM(y), (Py_ssize_t)PyArray_SIZE(y));
        Py_DECREF(y);
        return NULL;
    }
    const double *v = PyArray_DATA(y);
    for (int i = 0; i < self->m->nstate; i++)
        if (!isfinite(v[i])) {
            value_error("state entry %d (%s) = %g is not finite", i,
                         self->m->state_name[i], v[i]);
            Py_DECREF(y);
            return NULL;
        }
    return y;
}

static PyObject *Sim_set_state(SimObject *self, PyObject *args)
{
    double t; PyObject *o;
    if (!PyArg_ParseTuple(args, "dO", &t, &o)) return NULL;
    if (!ready(self)) return NULL;
    if (!isfinite(t)) { value_error("t = %g is not finite", t); return NULL; }
    PyArrayObject *y = state_arg(self, o);
    if (!y) return NULL;
    osom_data_set_state(self->d, t, PyArray_DATA(y));
    Py_DECREF(y);
    Py_RETURN_NONE;
}

static PyObject *Sim_rhs_impl(SimObject *self, PyObject *args, int want_sig)
{
    double t; PyObject *o;
    if (!PyArg_ParseTuple(args, "dO", &t, &o)) return NULL;
    if (!ready(self)) return NULL;
    PyArrayObject *y = state_arg(self, o);
    if (!y) return NULL;
    npy_intp n = want_sig ? self->m->nsignal : self->m->nstate;
    PyObject *r = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (!r) { Py_DECREF(y); return NULL; }
    double *out = PyArray_DATA((PyArrayObject *)r);
    if (want_sig) osom_rhs(self->d, t, PyArray_DATA(y), NULL, out);
    else osom_rhs(self->d, t, PyArray_DATA(y), out, NULL);
    Py_DECREF(y);
    return r;
}

static PyObject *Sim_rhs(SimObject *self, PyObject *args) { return Sim_rhs_impl(self, args, 0); }
static PyObject *Sim_signals(SimObject *self, PyObject *args) { return Sim_rhs_impl(self, args, 1); }

static int input_index(SimObject *self, const char *name)
{
    int i = osom_model_find_input(self->m, name);
    if (i < 0) {
        PyObject *known = names_tuple(self->m, self->m->ninput, osom_model_input_name);
        PyErr_Format(PyExc_ValueError, "unknown input '%s' (inputs: %R)", name, known);
        Py_XDECREF(known);
    }
    return i;
}

static PyObject *Sim_set_input(SimObject *self, PyObject *args)
{
    const char *name; double v;
    if (!PyArg_ParseTuple(args, "sd", &name, &v)) return NULL;
    if (!ready(self)) return NULL;
    int i = input_index(self, name);
    if (i < 0) return NULL;
    if (!isfinite(v)) { value_error("input %s = %g is not finite", name, v); return NULL; }
    osom_data_set_input(self->d, i, v);
    Py_RETURN_NONE;
}

static PyObject *Sim_get_input(SimObject *self, PyObject *args)
{
    const char *name;
    if (!PyArg_ParseTuple(args, "s", &name)) return NULL;
    if (!ready(self)) return NULL;
    int i = input_index(self, name);
    if (i < 0) return NULL;
    return PyFloat_FromDouble(osom_data_get_input(self->d, i));
}

static PyObject *Sim_set_solver(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"method", "rtol", "atol_scale", "h", "max_steps", NULL};
    osom_solver_opts o;
    osom_solver_defaults(&o);
    const char *method = "bdf";
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|sdddl", kwlist, &method, &o.rtol, &o.atol_scale, &o.h, &o.max_steps))
        return NULL;
    if (!ready(self)) return NULL;
    if (!strcmp(method, "bdf")) o.method = OSOM_BDF;
    else if (!strcmp(method, "adams")) o.method = OSOM_ADAMS;
    else if (!strcmp(method, "euler")) o.method = OSOM_EULER;
    else if (!strcmp(method, "rk4")) o.method = OSOM_RK4;
    else {
        PyErr_Format(PyExc_ValueError, "method = '%s' is unknown: allowed 'bdf', 'adams', 'euler', 'rk4'", method);
        return NULL;
    }
    char err[OSOM_ERRLEN];
    if (osom_data_set_solver(self->d, &o, err)) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    Py_RETURN_NONE;
}

static PyObject *Sim_run(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"t_end", "dt_out", NULL};
    double t_end, dt_out;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "dd", kwlist, &t_end, &dt_out)) return NULL;
    if (!ready(self)) return NULL;
    double t0 = osom_data_time(self->d);
    if (!isfinite(t_end) || t_end < t0) {
        value_error("t_end = %g is out of range: allowed [%g, inf) s (the current time onwards)", t_end, t0);
        return NULL;
    }
    if (!isfinite(dt_out) || !(dt_out > 0)) {
        value_error("dt_out = %g is out of range: allowed (0, inf) s", dt_out);
        return NULL;
    }
    long n = osom_run_rows(self->d, t_end, dt_out);
    if (n < 1 || n > 50000000) {
        value_error("dt_out = %g s over %g s asks for more than 5e7 output rows: allowed at most 5e7",
                    dt_out, t_end - t0);
        return NULL;
    }
    npy_intp dims[2] = {n, 1 + self->m->nstate + self->m->nsignal};
    PyArrayObject *rec = (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!rec) return NULL;
    long nrows = 0;
    double t_fail = t0;
    char err[OSOM_ERRLEN] = "";
    int rc;
    self->busy = 1;
    Py_BEGIN_ALLOW_THREADS
    rc = osom_run(self->d, t_end, dt_out, PyArray_DATA(rec), n, &nrows, &t_fail, err);
    Py_END_ALLOW_THREADS
    self->busy = 0;
    PyObject *recs = (PyObject *)rec;
    if (nrows < n) {
        /* a failed run keeps the rows it computed */
        PyObject *stop = PyLong_FromLong(nrows);
        PyObject *sl = stop ? PySlice_New(Py_None, stop, Py_None) : NULL;
        Py_XDECREF(stop);
        recs = sl ? PyObject_GetItem((PyObject *)rec, sl) : NULL;
        Py_XDECREF(sl);
        Py_DECREF(rec);
        if (!recs) return NULL;
    }
    PyObject *res = rc ? Py_BuildValue("(Nsd)", recs, err, t_fail) : Py_BuildValue("(NOd)", recs, Py_None, t_fail);
    return res;
}

static PyObject *Sim_stats(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!ready(self)) return NULL;
    long s[5];
    osom_data_stats(self->d, s);
    return Py_BuildValue("{s:l,s:l,s:l,s:l,s:l}", "steps", s[0], "rhs_evals", s[1], "jac_evals", s[2],
                         "err_test_fails", s[3], "nonlin_fails", s[4]);
}

static PyMethodDef Sim_methods[] = {
    {"run", (PyCFunction)(void (*)(void))Sim_run, METH_VARARGS | METH_KEYWORDS,
     "run(t_end, dt_out) -> (records, error or None, t_fail); records rows are [t, states, signals]"},
    {"rhs", (PyCFunction)Sim_rhs, METH_VARARGS, "rhs(t, y) -> dy/dt"},
    {"signals", (PyCFunction)Sim_signals, METH_VARARGS, "signals(t, y) -> recorded signals at (t, y)"},
    {"set_state", (PyCFunction)Sim_set_state, METH_VARARGS, "set_state(t, y)"},
    {"set_input", (PyCFunction)Sim_set_input, METH_VARARGS, "set_input(name, value)"},
    {"get_input", (PyCFunction)Sim_get_input, METH_VARARGS, "get_input(name) -> value"},
    {"set_solver", (PyCFunction)(void (*)(void))Sim_set_solver, METH_VARARGS | METH_KEYWORDS,
     "set_solver(method='bdf', rtol=1e-6, atol_scale=1, h=0, max_steps=500000)"},
    {"initial_state", (PyCFunction)Sim_initial_state, METH_NOARGS, "the model's initial state"},
    {"state_scale", (PyCFunction)Sim_state_scale, METH_NOARGS, "typical magnitude of each state"},
    {"stats", (PyCFunction)Sim_stats, METH_NOARGS, "solver statistics"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Sim_getset[] = {
    {"state", (getter)Sim_get_state, NULL, "current state (copy)", NULL},
    {"t", (getter)Sim_get_t, NULL, "current time (s)", NULL},
    {"state_names", (getter)Sim_names, NULL, "state names", (void *)0},
    {"state_units", (getter)Sim_names, NULL, "state units", (void *)1},
    {"signal_names", (getter)Sim_names, NULL, "signal names", (void *)2},
    {"signal_units", (getter)Sim_names, NULL, "signal units", (void *)3},
    {"input_names", (getter)Sim_names, NULL, "input names", (void *)4},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject SimType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "osom._core.Simulator",
    .tp_basicsize = sizeof(SimObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Simulator(nodes, components, fluid=None): a compiled hydraulic network",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Sim_init,
    .tp_dealloc = (destructor)Sim_dealloc,
    .tp_methods = Sim_methods,
    .tp_getset = Sim_getset,
};

static PyMethodDef core_methods[] = {
    {"component_types", core_component_types, METH_NOARGS, "the name table of every component type"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "_core", "osom's compiled core", -1, core_methods,
};

PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    if (PyType_Ready(&SimType) < 0) return NULL;
    PyObject *m = PyModule_Create(&core_module);
    if (!m) return NULL;
    Py_INCREF(&SimType);
    if (PyModule_AddObject(m, "Simulator", (PyObject *)&SimType) < 0) {
        Py_DECREF(&SimType);
        Py_DECREF(m);
        return NULL;
    }
    PyModule_AddStringConstant(m, "sundials_version", SUNDIALS_VERSION);
    return m;
}
