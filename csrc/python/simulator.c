/* simulator.c - the Simulator type of the extension: construction and
 * deallocation, the one-call-at-a-time claim, names, state, right-hand side,
 * Jacobian, meshes, poses, inputs and solver settings; run and stats are
 * run.c's, the model building build.c's.                                   */
#include "pyosom.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include "base/mesh.h"

static int Sim_init(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"nodes", "components", "fluid", "sea", "hydro", NULL};
    PyObject *nodes, *comps, *fluid = NULL, *sea = NULL, *hydro = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OOO", kwlist, &nodes, &comps, &fluid, &sea, &hydro)) return -1;
    if (self->m || self->busy) {      /* m is set whenever busy: a running Simulator is refused here too */
        PyErr_SetString(PyExc_RuntimeError, "Simulator is already initialised");
        return -1;
    }
    if (osom_py_build_model(self, nodes, comps, fluid, sea, hydro)) {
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

/* One call at a time.  The model (m) is immutable once built: its names, units,
 * meshes and Jacobian pattern may be read at any time (built()).  The data (d:
 * time, state, inputs, solver, scratch) belong to one call at a time: every
 * method that uses d claims the Simulator on entry and releases it on every
 * exit (the *_claimed wrappers over the method table; a live run, live_type.c, holds
 * the claim until it stops), both under the GIL, so
 * the check and the claim are one step.  Whatever runs in between - another
 * thread while run() has the GIL released (opening an export, integrating), a
 * thread switch or signal handler while a run re-acquires the GIL, Python code
 * called back by converting an argument, even on the same thread - finds the
 * Simulator claimed and gets RuntimeError at once.  __init__ refuses a built
 * Simulator; deallocation cannot happen during a call (the caller holds a
 * reference to self for its duration).  busy needs no atomics: this module does
 * not declare free-threading support, so CPython keeps the GIL when importing it. */
static int built(SimObject *s)
{
    if (!s->m || !s->d) { PyErr_SetString(PyExc_RuntimeError, "Simulator is not initialised"); return 0; }
    return 1;
}

int osom_py_sim_claim(SimObject *s)
{
    if (!built(s)) return 0;
    if (s->busy) {
        PyErr_SetString(PyExc_RuntimeError, "Simulator is already running: a call on it (run, step, rhs, ...) has not "
                                            "returned yet, in this or another thread; one call at a time (use one "
                                            "Simulator per thread)");
        return 0;
    }
    s->busy = 1;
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
    if (!built(self)) return NULL;
    switch ((int)(intptr_t)which) {
    case 0: return names_tuple(self->m, self->m->nstate, osom_model_state_name);
    case 1: return names_tuple(self->m, self->m->nstate, osom_model_state_unit);
    case 2: return names_tuple(self->m, self->m->nsignal, osom_model_signal_name);
    case 3: return names_tuple(self->m, self->m->nsignal, osom_model_signal_unit);
    case 5: return names_tuple(self->m, self->m->ninput, osom_model_input_unit);
    default: return names_tuple(self->m, self->m->ninput, osom_model_input_name);
    }
}

/* each input's allowed range (lo, hi), or None for any finite value (comp.h) */
static PyObject *Sim_input_ranges(SimObject *self, void *c)
{
    (void)c;
    if (!built(self)) return NULL;
    PyObject *t = PyTuple_New(self->m->ninput);
    if (!t) return NULL;
    for (int i = 0; i < self->m->ninput; i++) {
        double lo, hi;
        PyObject *r = osom_model_input_range(self->m, i, &lo, &hi) ? Py_BuildValue("(dd)", lo, hi)
                                                                   : (Py_INCREF(Py_None), Py_None);
        if (!r) { Py_DECREF(t); return NULL; }
        PyTuple_SET_ITEM(t, i, r);
    }
    return t;
}

static PyObject *Sim_get_state(SimObject *self, void *c)
{
    (void)c;
    return osom_py_vector(osom_data_state(self->d), self->m->nstate);
}

static PyObject *Sim_get_t(SimObject *self, void *c)
{
    (void)c;
    return PyFloat_FromDouble(osom_data_time(self->d));
}

static PyObject *Sim_initial_state(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!built(self)) return NULL;
    return osom_py_vector(self->m->y0, self->m->nstate);
}

static PyObject *Sim_state_scale(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!built(self)) return NULL;
    return osom_py_vector(self->m->state_scale, self->m->nstate);
}

static PyObject *ivec(const int *v, int n)
{
    npy_intp dim = n;
    PyObject *a = PyArray_SimpleNew(1, &dim, NPY_INT);
    if (a && n > 0) memcpy(PyArray_DATA((PyArrayObject *)a), v, (size_t)n * sizeof(int));
    return a;
}

/* the structural Jacobian pattern over the dynamic states and its colouring */
static PyObject *Sim_jacobian_pattern(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!built(self)) return NULL;
    const osom_model *m = self->m;
    int n = m->ndyn;
    int *color = malloc(((size_t)n + 1) * sizeof(int));
    if (!color) return PyErr_NoMemory();
    for (int c = 0; c < m->jac_ncolor; c++)
        for (int k = m->jac_color_start[c]; k < m->jac_color_start[c + 1]; k++) color[m->jac_color_cols[k]] = c;
    PyObject *r = Py_BuildValue("{s:N,s:N,s:N,s:N,s:i}", "states", ivec(m->dyn_idx, n),
                                "colptr", ivec(m->jac_colptr, n + 1), "rowind", ivec(m->jac_rowind, m->jac_nnz),
                                "color", ivec(color, n), "ncolor", m->jac_ncolor);
    free(color);
    return r;
}

/* names of the slow states (the multirate method's slow partition) */
static PyObject *Sim_slow_states(SimObject *self, void *c)
{
    (void)c;
    if (!built(self)) return NULL;
    PyObject *l = PyList_New(0);
    for (int i = 0; l && i < self->m->nstate; i++) {
        if (!osom_model_state_slow(self->m, i)) continue;
        PyObject *s = PyUnicode_FromString(osom_model_state_name(self->m, i));
        if (!s || PyList_Append(l, s)) { Py_XDECREF(s); Py_CLEAR(l); break; }
        Py_DECREF(s);
    }
    if (!l) return NULL;
    PyObject *t = PyList_AsTuple(l);
    Py_DECREF(l);
    return t;
}

/* a time argument: finite (rhs, signals, poses, jacobian and set_state alike) */
static int time_arg(double t)
{
    if (!isfinite(t)) {
        osom_py_value_error("t = %g is out of range: allowed any finite time (s); nan and inf are not finite", t);
        return -1;
    }
    return 0;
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
            osom_py_value_error("state entry %d (%s) = %g is not finite", i,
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
    if (time_arg(t)) return NULL;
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
    if (time_arg(t)) return NULL;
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

/* jacobian(t, y, local_dq=False) -> (ndyn, ndyn) d(dy/dt)/dy over the dynamic
 * states (the order of jacobian_pattern()['states']), assembled by the chain
 * rule from the components' partial derivatives */
static PyObject *Sim_jacobian(SimObject *self, PyObject *args)
{
    double t; PyObject *o; int local_dq = 0;
    if (!PyArg_ParseTuple(args, "dO|p", &t, &o, &local_dq)) return NULL;
    if (time_arg(t)) return NULL;
    PyArrayObject *y = state_arg(self, o);
    if (!y) return NULL;
    npy_intp dim[2] = {self->m->ndyn, self->m->ndyn};
    PyObject *r = PyArray_SimpleNew(2, dim, NPY_DOUBLE);
    if (!r) { Py_DECREF(y); return NULL; }
    int rc = osom_jacobian(self->d, t, PyArray_DATA(y), local_dq, PyArray_DATA((PyArrayObject *)r), 1, NULL);
    Py_DECREF(y);
    if (rc == -1) { Py_DECREF(r); return PyErr_NoMemory(); }
    if (rc == -2) {
        Py_DECREF(r);
        PyErr_Format(PyExc_RuntimeError, "the outputs of '%s' read a link of its own or a higher level, which the "
                     "level rule of the assembled Jacobian forbids", self->m->comp[self->d->jac_level_comp].name);
        return NULL;
    }
    if (rc > 0) {
        char msg[OSOM_ERRLEN];
        int b = self->d->jac_bad_row, c = self->d->jac_bad_comp;
        if (b >= 0)
            snprintf(msg, sizeof msg, "the Jacobian at t = %g s is not finite: the derivative of '%s' or its partial "
                     "derivatives overflow at this state", t, self->m->state_name[b]);
        else
            snprintf(msg, sizeof msg, "the Jacobian at t = %g s is not finite: the partial derivatives of the outputs "
                     "of '%s' overflow at this state", t, c >= 0 ? self->m->comp[c].name : "?");
        Py_DECREF(r);
        PyErr_SetString(PyExc_ValueError, msg);
        return NULL;
    }
    return r;
}

/* meshes() -> {body: (nodes (n, 3) in body coordinates, z down; triangles (m, 3);
 * quads (k, 4))}, 0-based node numbers, all parts of a body together */
static PyObject *Sim_meshes(SimObject *self, PyObject *noargs)
{
    (void)noargs;
    if (!built(self)) return NULL;
    PyObject *out = PyDict_New();
    if (!out) return NULL;
    for (int b = 0; b < osom_model_nbody(self->m); b++) {
        osom_body ob;
        osom_body_init(&ob);
        char err[OSOM_ERRLEN] = "";
        if (osom_model_body_mesh(self->m, b, &ob, err, sizeof err)) {
            osom_body_free(&ob);
            Py_DECREF(out);
            PyErr_SetString(PyExc_RuntimeError, err);
            return NULL;
        }
        osom_mesh mm;
        osom_mesh_init(&mm, "", 0.7f, 0.7f, 0.7f);
        int rc = osom_body_merge(&ob, "", -1.0, &mm);
        osom_body_free(&ob);
        if (rc) { osom_mesh_free(&mm); Py_DECREF(out); return PyErr_NoMemory(); }
        npy_intp dn[2] = {mm.nnode, 3}, dt[2] = {mm.ntri, 3}, dq[2] = {mm.nquad, 4};
        PyObject *N = PyArray_SimpleNew(2, dn, NPY_DOUBLE), *T = PyArray_SimpleNew(2, dt, NPY_INT32),
                 *Q = PyArray_SimpleNew(2, dq, NPY_INT32);
        if (!N || !T || !Q) { Py_XDECREF(N); Py_XDECREF(T); Py_XDECREF(Q); osom_mesh_free(&mm); Py_DECREF(out); return NULL; }
        if (mm.nnode) memcpy(PyArray_DATA((PyArrayObject *)N), mm.xyz, sizeof(double) * 3 * (size_t)mm.nnode);
        int *t = PyArray_DATA((PyArrayObject *)T), *q = PyArray_DATA((PyArrayObject *)Q);
        for (int i = 0; i < 3 * mm.ntri; i++) t[i] = mm.tri[i];
        for (int i = 0; i < 4 * mm.nquad; i++) q[i] = mm.quad[i];
        osom_mesh_free(&mm);
        PyObject *tup = Py_BuildValue("(NNN)", N, T, Q);
        if (!tup || PyDict_SetItemString(out, osom_model_body_name(self->m, b), tup)) {
            Py_XDECREF(tup); Py_DECREF(out); return NULL;
        }
        Py_DECREF(tup);
    }
    return out;
}

/* poses(t, y) -> (names, array (nbody, 12)): R row-major then origin, in {n} */
static PyObject *Sim_poses(SimObject *self, PyObject *args)
{
    double t; PyObject *o;
    if (!PyArg_ParseTuple(args, "dO", &t, &o)) return NULL;
    if (time_arg(t)) return NULL;
    PyArrayObject *y = state_arg(self, o);
    if (!y) return NULL;
    int nb = osom_model_nbody(self->m);
    npy_intp dims[2] = {nb, 12};
    PyObject *r = PyArray_ZEROS(2, dims, NPY_DOUBLE, 0);
    PyObject *names = PyTuple_New(nb);
    if (!r || !names) { Py_XDECREF(r); Py_XDECREF(names); Py_DECREF(y); return NULL; }
    for (int i = 0; i < nb; i++) {
        PyObject *s = PyUnicode_FromString(osom_model_body_name(self->m, i));
        if (!s) { Py_DECREF(r); Py_DECREF(names); Py_DECREF(y); return NULL; }
        PyTuple_SET_ITEM(names, i, s);
    }
    if (nb) osom_poses(self->d, t, PyArray_DATA(y), PyArray_DATA((PyArrayObject *)r));
    Py_DECREF(y);
    return Py_BuildValue("(NN)", names, r);
}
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
    int i = input_index(self, name);
    if (i < 0) return NULL;
    char err[OSOM_ERRLEN];
    if (osom_model_input_check(self->m, i, v, err)) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    osom_data_set_input(self->d, i, v);
    Py_RETURN_NONE;
}

static PyObject *Sim_get_input(SimObject *self, PyObject *args)
{
    const char *name;
    if (!PyArg_ParseTuple(args, "s", &name)) return NULL;
    int i = input_index(self, name);
    if (i < 0) return NULL;
    return PyFloat_FromDouble(osom_data_get_input(self->d, i));
}

static PyObject *Sim_set_solver(SimObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"method", "rtol", "atol_scale", "h", "max_steps", "h_slow", "jacobian", "h_min", NULL};
    osom_solver_opts o;
    osom_solver_defaults(&o);
    const char *method = "bdf", *jac = "auto";
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|sdddldsd", kwlist, &method, &o.rtol, &o.atol_scale, &o.h,
                                     &o.max_steps, &o.h_slow, &jac, &o.h_min))
        return NULL;
    if (!strcmp(jac, "auto")) o.jacobian = OSOM_JAC_AUTO;
    else if (!strcmp(jac, "dense")) o.jacobian = OSOM_JAC_DENSE;
    else if (!strcmp(jac, "sparse")) o.jacobian = OSOM_JAC_SPARSE;
    else if (!strcmp(jac, "analytic")) o.jacobian = OSOM_JAC_ANALYTIC;
    else {
        PyErr_Format(PyExc_ValueError, "solver.jacobian = '%s' is unknown: allowed 'auto', 'dense', 'sparse', 'analytic'",
                     jac);
        return NULL;
    }
    if (!strcmp(method, "bdf")) o.method = OSOM_BDF;
    else if (!strcmp(method, "adams")) o.method = OSOM_ADAMS;
    else if (!strcmp(method, "euler")) o.method = OSOM_EULER;
    else if (!strcmp(method, "rk4")) o.method = OSOM_RK4;
    else if (!strcmp(method, "mri")) o.method = OSOM_MRI;
    else {
        PyErr_Format(PyExc_ValueError, "method = '%s' is unknown: allowed 'bdf', 'adams', 'euler', 'rk4', 'mri'", method);
        return NULL;
    }
    char err[OSOM_ERRLEN];
    if (osom_data_set_solver(self->d, &o, err)) { PyErr_SetString(PyExc_ValueError, err); return NULL; }
    Py_RETURN_NONE;
}


/* the methods that use the data, each claiming the Simulator for its whole
 * duration (claim above); the flag is cleared on every exit of fn */
#define CLAIMED(fn, params, args)                                                         \
    static PyObject *fn##_claimed params                                                  \
    {                                                                                     \
        if (!osom_py_sim_claim(self)) return NULL;                                                    \
        PyObject *r = fn args;                                                            \
        self->busy = 0;                                                                   \
        return r;                                                                         \
    }
/* the three signatures: parameters, then the call's arguments (CLAIMED_ expands
 * them into CLAIMED's last two) */
#define ARGS (SimObject *self, PyObject *a), (self, a)
#define KW (SimObject *self, PyObject *a, PyObject *kw), (self, a, kw)
#define GET (SimObject *self, void *c), (self, c)
#define CLAIMED_(fn, how) CLAIMED(fn, how)
CLAIMED_(osom_py_sim_run, KW)
CLAIMED_(Sim_set_solver, KW)
CLAIMED_(Sim_rhs, ARGS)
CLAIMED_(Sim_jacobian, ARGS)
CLAIMED_(Sim_signals, ARGS)
CLAIMED_(Sim_poses, ARGS)
CLAIMED_(Sim_set_state, ARGS)
CLAIMED_(Sim_set_input, ARGS)
CLAIMED_(Sim_get_input, ARGS)
CLAIMED_(osom_py_sim_stats, ARGS)
CLAIMED_(Sim_get_state, GET)
CLAIMED_(Sim_get_t, GET)
#undef CLAIMED_
#undef GET
#undef KW
#undef ARGS
#undef CLAIMED

/* True while a call that uses the data is under way (any thread) */
static PyObject *Sim_get_running(SimObject *self, void *c)
{
    (void)c;
    return PyBool_FromLong(self->busy);
}

static PyMethodDef Sim_methods[] = {
    {"run", (PyCFunction)(void (*)(void))osom_py_sim_run_claimed, METH_VARARGS | METH_KEYWORDS,
     "run(t_end, dt_out, vtf=None, vtk=None, fps=50, vtf_method='transformations', carpet=None, stl=None, detached=True)"
     " -> (records, solver error or None, t_fail, I/O error or None, scene stats or None, solver stats); "
     "rows [t, states, signals]. On the main thread the signal handlers run every few ms of the run: an exception "
     "one raises stops it at its last completed step and is raised with the rows so far as ._osom_records"},
    {"rhs", (PyCFunction)Sim_rhs_claimed, METH_VARARGS, "rhs(t, y) -> dy/dt"},
    {"jacobian", (PyCFunction)Sim_jacobian_claimed, METH_VARARGS,
     "jacobian(t, y, local_dq=False) -> (ndyn, ndyn) Jacobian over the dynamic states, assembled by the chain rule"},
    {"signals", (PyCFunction)Sim_signals_claimed, METH_VARARGS, "signals(t, y) -> recorded signals at (t, y)"},
    {"meshes", (PyCFunction)Sim_meshes, METH_NOARGS, "meshes() -> {body: (nodes, triangles, quads)} in body coordinates"},
    {"poses", (PyCFunction)Sim_poses_claimed, METH_VARARGS,
     "poses(t, y) -> (body names, (nbody, 12) array: R row-major, origin; in {n})"},
    {"set_state", (PyCFunction)Sim_set_state_claimed, METH_VARARGS, "set_state(t, y)"},
    {"set_input", (PyCFunction)Sim_set_input_claimed, METH_VARARGS, "set_input(name, value)"},
    {"get_input", (PyCFunction)Sim_get_input_claimed, METH_VARARGS, "get_input(name) -> value"},
    {"set_solver", (PyCFunction)(void (*)(void))Sim_set_solver_claimed, METH_VARARGS | METH_KEYWORDS,
     "set_solver(method='bdf', rtol=1e-6, atol_scale=1, h=0, max_steps=500000, h_slow=0.01, jacobian='auto')"},
    {"initial_state", (PyCFunction)Sim_initial_state, METH_NOARGS, "the model's initial state"},
    {"state_scale", (PyCFunction)Sim_state_scale, METH_NOARGS, "typical magnitude of each state"},
    {"stats", (PyCFunction)osom_py_sim_stats_claimed, METH_NOARGS, "solver statistics"},
    {"jacobian_pattern", (PyCFunction)Sim_jacobian_pattern, METH_NOARGS,
     "structural Jacobian pattern over the dynamic states: dict(states, colptr, rowind, color, ncolor)"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef Sim_getset[] = {
    {"state", (getter)Sim_get_state_claimed, NULL, "current state (copy)", NULL},
    {"t", (getter)Sim_get_t_claimed, NULL, "current time (s)", NULL},
    {"running", (getter)Sim_get_running, NULL, "True while a call on it (run, step, rhs, ...) is under way", NULL},
    {"state_names", (getter)Sim_names, NULL, "state names", (void *)0},
    {"state_units", (getter)Sim_names, NULL, "state units", (void *)1},
    {"signal_names", (getter)Sim_names, NULL, "signal names", (void *)2},
    {"signal_units", (getter)Sim_names, NULL, "signal units", (void *)3},
    {"input_names", (getter)Sim_names, NULL, "input names", (void *)4},
    {"input_units", (getter)Sim_names, NULL, "input units", (void *)5},
    {"input_ranges", (getter)Sim_input_ranges, NULL, "each input's allowed range (lo, hi), or None: any finite value", NULL},
    {"slow_states", (getter)Sim_slow_states, NULL, "names of the slow states (multirate: the slow part)", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

PyTypeObject osom_py_sim_type = {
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

