/* module.c - the CPython extension osom._core: its functions, types and
 * constants. */
/* _core.component_types()   -> the name table of every component type
 * _core.Simulator(nodes, components, fluid)   (simulator.c, build.c, run.c)
 *     .run(t_end, dt_out)   -> (records, error or None, t_fail)
 *     .rhs(t, y), .signals(t, y), .state, .t, .set_state(t, y),
 *     .set_input(name, v), .get_input(name), .set_solver(...), .stats()
 * _core.carpet(centre_n, centre_e) -> the VTF export's wave carpet (its default size)
 * Waves (wavefield.c): jonswap, spectrum, spectrum_moment, spreading, wave_number,
 * discretise, rng_uniform, rng_raw, and the WaveField type (a built osom_sea:
 * .elevation, .pressure, .k, .m0()).
 * Bad input raises ValueError naming the parameter and its allowed range.
 * The GIL is released only around pure-C loops (integration, wave sums); a
 * run on the main thread takes it back every few ms to run the signal
 * handlers (Ctrl-C stops the run, keeping its rows).                      */
#include "pyosom.h"
#include "core/names.h"
#include "base/mesh.h"
#include "export/scene.h"

#include <stdio.h>
#include <string.h>
#include <sundials/sundials_config.h>

static PyObject *list_of_specs(const osom_var_spec *v, int n)
{
    PyObject *l = PyList_New(n);
    if (!l) return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *t = Py_BuildValue("(ssdz)", v[i].name, v[i].unit, v[i].scale, v[i].doc);
        if (!t) { Py_DECREF(l); return NULL; }
        PyList_SET_ITEM(l, i, t);
    }
    return l;
}

/* every non-tank node's states and signals (core/layout.c), as component_types' */
static PyObject *core_node_variables(PyObject *self, PyObject *noargs)
{
    (void)self; (void)noargs;
    PyObject *states = list_of_specs(osom_node_states, 3), *signals = list_of_specs(osom_node_signals, 2);
    PyObject *d = states && signals ? Py_BuildValue("{s:O,s:O}", "states", states, "signals", signals) : NULL;
    Py_XDECREF(states);
    Py_XDECREF(signals);
    return d;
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
            PyObject *t = Py_BuildValue("{s:s,s:s,s:d,s:d,s:d,s:O,s:i,s:s,s:O}", "name", p->name, "unit", p->unit,
                                        "default", p->def, "lo", p->lo, "hi", p->hi,
                                        "lo_open", p->lo_open ? Py_True : Py_False, "len", p->len, "doc", p->doc,
                                        "tunable", p->tunable ? Py_True : Py_False);
            if (!t) goto fail;
            PyList_SET_ITEM(params, i, t);
        }
        states = list_of_specs(T->states, T->nx);
        signals = list_of_specs(T->signals, T->nsig);
        outs = list_of_specs(T->outs, T->nout);
        inputs = list_of_specs(T->inputs, T->nu);
        if (!states || !signals || !outs || !inputs) goto fail;
        d = Py_BuildValue("{s:s,s:O,s:O,s:O,s:O,s:O,s:O,s:i,s:i,s:z,s:O}", "doc", T->doc, "ports", ports,
                          "params", params, "states", states, "signals", signals, "outputs", outs,
                          "inputs", inputs, "min_links", T->min_links, "max_links", T->max_links,
                          "link_out", T->link_out, "analytic_jacobian", T->jac ? Py_True : Py_False);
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


/* bench_mass_matrix(n) -> dict of seconds per call (benchmarks/bench_mass_matrix.c) */
double osom_bench_mass_matrix(long n, double out[4]);

static PyObject *core_bench_mass_matrix(PyObject *self, PyObject *args)
{
    (void)self;
    long n;
    if (!PyArg_ParseTuple(args, "l", &n)) return NULL;
    if (n < 1 || n > 100000000L) { osom_py_value_error("n = %g must be in [1, 1e8]", (double)n); return NULL; }
    double t[4], sink;
    Py_BEGIN_ALLOW_THREADS
    sink = osom_bench_mass_matrix(n, t);
    Py_END_ALLOW_THREADS
    return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d}", "mass_matrix", t[0], "bias", t[1],
                         "build_and_solve_9x9", t[2], "vessel_solve_6x6", t[3], "checksum", sink);
}

static PyObject *core_have_sparse(PyObject *self, PyObject *noargs)
{
    (void)self; (void)noargs;
    return PyBool_FromLong(osom_have_sparse());
}

/* carpet(centre_n, centre_e) -> (nodes (n, 3) in NED at z = 0, quads (m, 4) 0-based,
 * (length, width, nx, ny)): the wave carpet the VTF export draws (osom_mesh_carpet with
 * osom_scene_defaults' size), for the live view (osom/live_server) */
static PyObject *core_carpet(PyObject *self, PyObject *args)
{
    (void)self;
    double cx, cy;
    if (!PyArg_ParseTuple(args, "dd", &cx, &cy)) return NULL;
    osom_scene_opts o;
    osom_scene_defaults(&o);
    osom_mesh cm;
    osom_mesh_init(&cm, "sea", 0.2f, 0.4f, 0.8f);
    char err[OSOM_ERRLEN] = "";
    if (osom_mesh_carpet(o.carpet_length, o.carpet_width, o.carpet_nx, o.carpet_ny, cx, cy, &cm, err, sizeof err)) {
        osom_mesh_free(&cm);
        PyErr_SetString(PyExc_ValueError, err);
        return NULL;
    }
    npy_intp dn[2] = {cm.nnode, 3}, dq[2] = {cm.nquad, 4};
    PyObject *N = PyArray_SimpleNew(2, dn, NPY_DOUBLE), *Q = PyArray_SimpleNew(2, dq, NPY_INT32);
    if (!N || !Q) { Py_XDECREF(N); Py_XDECREF(Q); osom_mesh_free(&cm); return NULL; }
    memcpy(PyArray_DATA((PyArrayObject *)N), cm.xyz, sizeof(double) * 3 * (size_t)cm.nnode);
    int *q = PyArray_DATA((PyArrayObject *)Q);
    for (int i = 0; i < 4 * cm.nquad; i++) q[i] = cm.quad[i];
    osom_mesh_free(&cm);
    return Py_BuildValue("(NN(ddii))", N, Q, o.carpet_length, o.carpet_width, o.carpet_nx, o.carpet_ny);
}

static PyMethodDef core_methods[] = {
    {"component_types", core_component_types, METH_NOARGS, "the name table of every component type"},
    {"node_variables", core_node_variables, METH_NOARGS,
     "every node's states and signals as (name, unit, scale, doc), in component_types' form"},
    {"carpet", core_carpet, METH_VARARGS,
     "carpet(centre_n, centre_e) -> (nodes, quads, (length, width, nx, ny)): the VTF export's wave carpet"},
    {"have_sparse", core_have_sparse, METH_NOARGS, "True when built with SUNDIALS' KLU (solver.jacobian = 'sparse')"},
    {"bench_mass_matrix", core_bench_mass_matrix, METH_VARARGS,
     "bench_mass_matrix(n) -> seconds per call of B(q), the bias, the 9x9 build+solve and the 6x6 vessel solve"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "_core", "osom's compiled core", -1, core_methods,
};

PyMODINIT_FUNC PyInit__core(void)
{
    if (osom_py_numpy_import() < 0) return NULL;
    if (PyType_Ready(&osom_py_sim_type) < 0) return NULL;
    PyObject *m = PyModule_Create(&core_module);
    if (!m) return NULL;
    Py_INCREF(&osom_py_sim_type);
    if (PyModule_AddObject(m, "Simulator", (PyObject *)&osom_py_sim_type) < 0) {
        Py_DECREF(&osom_py_sim_type);
        Py_DECREF(m);
        return NULL;
    }
    if (PyType_Ready(&osom_py_live_type) < 0) { Py_DECREF(m); return NULL; }
    Py_INCREF(&osom_py_live_type);
    if (PyModule_AddObject(m, "Live", (PyObject *)&osom_py_live_type) < 0) {
        Py_DECREF(&osom_py_live_type);
        Py_DECREF(m);
        return NULL;
    }
    if (PyType_Ready(&osom_py_wave_type) < 0) { Py_DECREF(m); return NULL; }
    Py_INCREF(&osom_py_wave_type);
    if (PyModule_AddObject(m, "WaveField", (PyObject *)&osom_py_wave_type) < 0) {
        Py_DECREF(&osom_py_wave_type);
        Py_DECREF(m);
        return NULL;
    }
    if (PyModule_AddFunctions(m, osom_py_wave_methods) < 0) { Py_DECREF(m); return NULL; }
    PyModule_AddStringConstant(m, "sundials_version", SUNDIALS_VERSION);
    return m;
}
