/* test_core.c - C unit tests of osom's core (core/): model building and its
 * errors, the parameter layout, small networks through the sim.h API against
 * closed forms (a closed volume, a network's right-hand side), failed and
 * polled runs, one model shared by several data and threads. */
/* The component types have test_hydraulics.c, the waves test_waves.c.  The
 * last line printed is "N passed, M failed"; the exit status is non-zero if
 * anything failed.  Built by CMake with -DOSOM_C_TESTS=ON (target test_core);
 * run under AddressSanitizer/LeakSanitizer by .ci/asan.sh.                  */
#include "harness.h"
#include "core/names.h"
#include "core/live.h"
#include "core/live_test.h"     /* osom_live_realloc, osom_live_stopping */
#include <time.h>

/* ---- model building ------------------------------------------------------------------ */

static void test_builder_errors(void)
{
    SECTION("model builder errors");
    char err[OSOM_ERRLEN];
    osom_model *m = osom_model_new();
    CHECK(m != NULL, "model_new");
    int tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    int line = osom_model_add_node(m, "line", 0, 0.01, 1e5, err);
    CHECK(tank == 0 && line == 1, "node indices");
    int ports[2] = {tank, line};
    err[0] = 0;
    CHECK_ERR(osom_model_add_comp(m, "pumpp", "pump", ports, 2, NULL, 0, err), err, "pumpp");
    CHECK(strstr(err, "unknown component type") && strstr(err, "pump"), "unknown type lists the known ones: %s", err);
    int pump = osom_model_add_comp(m, "pump", "pump", ports, 2, NULL, 0, err);
    CHECK(pump == 0, "add pump");
    /* unknown parameter */
    double v = 1.0;
    CHECK_ERR(osom_model_set_param(m, pump, "q_nominal", &v, 1, err), err, "q_nominal");
    CHECK(strstr(err, "q_nom") != NULL, "unknown parameter lists the known ones: %s", err);
    /* out of range, names the parameter, its value and its range */
    v = -1.0;
    CHECK_ERR(osom_model_set_param(m, pump, "q_nom", &v, 1, err), err, "pump.q_nom");
    CHECK(strstr(err, "-1") && strstr(err, "range"), "out-of-range message gives value and range: %s", err);
    v = 2.0;
    CHECK_ERR(osom_model_set_param(m, pump, "mode", &v, 1, err), err, "pump.mode");
    /* open lower bound */
    v = 0.0;
    CHECK_ERR(osom_model_set_param(m, pump, "p_set", &v, 1, err), err, "pump.p_set");
    /* NaN and infinity */
    v = NAN;
    CHECK_ERR(osom_model_set_param(m, pump, "leakage", &v, 1, err), err, "pump.leakage");
    v = INFINITY;
    CHECK_ERR(osom_model_set_param(m, pump, "q_nom", &v, 1, err), err, "pump.q_nom");
    double two[2] = {1, 2};
    CHECK_ERR(osom_model_set_param(m, pump, "q_nom", two, 2, err), err, "pump.q_nom");
    CHECK_ERR(osom_model_set_param(m, 7, "q_nom", two, 1, err), err, "q_nom");
    /* a good value still goes in */
    v = 0.02;
    CHECK(osom_model_set_param(m, pump, "q_nom", &v, 1, err) == 0, "valid parameter accepted");
    /* duplicate names: component, node, and across the two */
    CHECK_ERR(osom_model_add_comp(m, "pump", "pump", ports, 2, NULL, 0, err), err, "pump");
    CHECK(strstr(err, "twice") != NULL, "duplicate message: %s", err);
    CHECK_ERR(osom_model_add_node(m, "line", 0, 0.01, 1e5, err), err, "line");
    CHECK_ERR(osom_model_add_comp(m, "orifice", "line", ports, 2, NULL, 0, err), err, "line");
    CHECK_ERR(osom_model_add_node(m, "pump", 0, 0.01, 1e5, err), err, "pump");
    /* bad names */
    CHECK_ERR(osom_model_add_node(m, "a.b", 0, 0.01, 1e5, err), err, "a.b");
    CHECK_ERR(osom_model_add_node(m, "", 0, 0.01, 1e5, err), err, "name");
    /* wrong port counts and bad port / link indices */
    CHECK_ERR(osom_model_add_comp(m, "orifice", "orf", ports, 1, NULL, 0, err), err, "orf");
    CHECK(strstr(err, "2 ports") != NULL, "port count message: %s", err);
    CHECK_ERR(osom_model_add_comp(m, "valve43", "v", ports, 2, NULL, 0, err), err, "4 ports");
    int badports[2] = {0, 9};
    CHECK_ERR(osom_model_add_comp(m, "orifice", "orf", badports, 2, NULL, 0, err), err, "9");
    int links[1] = {-1};
    CHECK_ERR(osom_model_add_comp(m, "compensator", "comp", ports, 2, links, 1, err), err, "-1");
    {
        /* links may name components added later; one that never exists fails at finalize */
        osom_model *m2 = osom_model_new();
        int t2 = osom_model_add_node(m2, "tank", 1, 0.0, 1e5, err);
        int n2 = osom_model_add_node(m2, "n", 0, 1e-3, 1e5, err);
        int p2[2] = {n2, t2}, l2[1] = {7};
        CHECK(osom_model_add_comp(m2, "compensator", "comp", p2, 2, l2, 1, err) >= 0, "forward link accepted: %s", err);
        CHECK_ERR(osom_model_finalize(m2, err), err, "does not exist");
        osom_model_free(m2);
    }
    CHECK_ERR(osom_model_add_comp(m, "compensator", "comp", ports, 2, NULL, 0, err), err, "links");
    /* node errors */
    CHECK_ERR(osom_model_add_node(m, "n1", 0, 0.0, 1e5, err), err, "volume");
    CHECK_ERR(osom_model_add_node(m, "n2", 0, NAN, 1e5, err), err, "volume");
    CHECK_ERR(osom_model_add_node(m, "n3", 0, 0.01, -5.0, err), err, "p0");
    CHECK_ERR(osom_model_add_node(m, "n4", 0, 0.01, NAN, err), err, "p0");
    /* fluid errors */
    CHECK_ERR(osom_model_set_fluid(m, "density", 870, err), err, "density");
    CHECK_ERR(osom_model_set_fluid(m, "beta", 0.0, err), err, "fluid.beta");
    CHECK_ERR(osom_model_set_fluid(m, "rho", NAN, err), err, "fluid.rho");
    CHECK(osom_model_set_fluid(m, "beta", 1.5e9, err) == 0, "valid fluid property");
    /* initial-state overrides */
    CHECK_ERR(osom_model_set_init(m, pump, "x", 1.0, err), err, "x");
    CHECK_ERR(osom_model_set_init(m, pump, "volume", NAN, err), err, "volume");
    CHECK(osom_model_set_init(m, pump, "volume", 0.5, err) == 0, "valid initial state");
    /* cross-parameter check reported by finalize, naming the component and parameter */
    int cv = osom_model_add_comp(m, "check_valve", "cv", ports, 2, NULL, 0, err);
    v = 0.5e5;
    CHECK(osom_model_set_param(m, cv, "p_open", &v, 1, err) == 0, "p_open in its own range");
    CHECK_ERR(osom_model_finalize(m, err), err, "p_open");
    CHECK(strstr(err, "cv") != NULL, "finalize error names the component: %s", err);
    /* data for an unfinalized model is refused */
    err[0] = 0;
    CHECK(osom_data_new(m, err) == NULL && strstr(err, "finalized"), "data_new needs a finalized model: %s", err);
    osom_model_free(m);

    /* a model that finalizes: then it is frozen */
    m = osom_model_new();
    tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    line = osom_model_add_node(m, "line", 0, 0.01, 1e5, err);
    int p2[2] = {tank, line};
    pump = osom_model_add_comp(m, "pump", "pump", p2, 2, NULL, 0, err);
    CHECK(osom_model_finalize(m, err) == 0, "finalize: %s", err);
    CHECK(osom_model_finalize(m, err) == 0, "finalize twice is fine");
    v = 0.01;
    CHECK_ERR(osom_model_set_param(m, pump, "q_nom", &v, 1, err), err, "finalized");
    CHECK_ERR(osom_model_add_node(m, "late", 0, 0.01, 1e5, err), err, "finalized");
    CHECK_ERR(osom_model_add_comp(m, "orifice", "late", p2, 2, NULL, 0, err), err, "finalized");
    CHECK_ERR(osom_model_set_init(m, pump, "volume", 1.0, err), err, "finalized");
    /* bad solver settings */
    osom_data *d = osom_data_new(m, err);
    osom_solver_opts o;
    osom_solver_defaults(&o);
    o.rtol = 0.0;
    CHECK_ERR(osom_data_set_solver(d, &o, err), err, "rtol");
    osom_solver_defaults(&o);
    o.method = OSOM_RK4;
    CHECK_ERR(osom_data_set_solver(d, &o, err), err, "h");
    osom_solver_defaults(&o);
    o.max_steps = 0;
    CHECK_ERR(osom_data_set_solver(d, &o, err), err, "max_steps");
    osom_solver_defaults(&o);
    o.method = 9;
    CHECK_ERR(osom_data_set_solver(d, &o, err), err, "method");
    /* bad run arguments */
    double rec[64 * 8];
    long nrows = -1;
    double t_fail = -1;
    CHECK_ERR(osom_run(d, -1.0, 0.1, rec, 64, &nrows, &t_fail, err), err, "t_end");
    CHECK_ERR(osom_run(d, NAN, 0.1, rec, 64, &nrows, &t_fail, err), err, "t_end");
    CHECK_ERR(osom_run(d, 1.0, 0.0, rec, 64, &nrows, &t_fail, err), err, "dt_out");
    CHECK_ERR(osom_run(d, 1.0, 0.01, rec, 64, &nrows, &t_fail, err), err, "rows");
    CHECK(nrows == 0, "nothing written on a refused run");
    osom_data_free(d);
    osom_model_free(m);
}

static void test_param_layout(void)
{
    SECTION("parameter layout");
    const osom_comp_type *T = &osom_type_controller;
    int n = 0;
    for (int i = 0; i < T->np; i++) n += T->params[i].len > 1 ? 1 + T->params[i].len : 1;
    CHECK(osom_param_size(T) == n, "controller parameter vector length");
    int it = osom_param_index(T, "schedule_t"), ix = osom_param_index(T, "schedule_x");
    CHECK(it >= 0 && ix == it + 1, "schedule arrays");
    CHECK(osom_param_offset(T, ix) - osom_param_offset(T, it) == 1 + OSOM_MAX_ARRAY, "array slot = count + entries");
    CHECK(osom_param_index(T, "nope") == -1, "unknown parameter index");
    /* every registered type is findable and every table entry is sane */
    for (int k = 0; k < osom_n_comp_types; k++) {
        const osom_comp_type *C = osom_comp_types[k];
        CHECK(osom_comp_find(C->name) == C, "find %s", C->name);
        CHECK(C->eval != NULL, "%s has eval", C->name);
        CHECK(C->nports <= OSOM_MAX_PORTS && C->max_links <= OSOM_MAX_LINKS, "%s limits", C->name);
        {
            /* the instance uses a prefix of the state table at the defaults */
            static double pd[4096];
            CHECK(osom_param_size(C) <= 4096, "%s parameter vector size", C->name);
            for (int i = 0; i < C->np; i++)
                pd[osom_param_offset(C, i)] = C->params[i].len > 1 ? 0.0 : C->params[i].def;
            int nx = C->nstates ? C->nstates(pd) : C->nx;
            CHECK(nx >= 0 && nx <= C->nx, "%s uses %d of its %d states", C->name, nx, C->nx);
            if (C->poses) CHECK(C->bodies && C->nbody_max > 0, "%s names its bodies", C->name);
        }
        for (int i = 0; i < C->np; i++) {
            const osom_param_spec *ps = &C->params[i];
            if (ps->len == 1)
                CHECK(ps->def >= ps->lo && ps->def <= ps->hi && !(ps->lo_open && ps->def == ps->lo),
                      "%s.%s default %g inside its own range", C->name, ps->name, ps->def);
        }
        if (C->nout) CHECK(C->outputs != NULL, "%s has outputs()", C->name);
        if (C->max_links) CHECK(C->link_out != NULL, "%s says which output it reads", C->name);
    }
    CHECK(osom_comp_find("nope") == NULL, "unknown type");
    CHECK(osom_comp_find("accumulator") == &osom_type_accumulator, "osom_type_accumulator registered");
}

/* the bounded "known: a, b, ..." lists of the error messages never overrun their
 * buffer, whatever the names' lengths (the strncat idiom they replaced did once its
 * list passed the buffer's end) */
static void test_names_append(void)
{
    char buf[32 + 8];
    memset(buf, 'Z', sizeof buf);
    buf[0] = '\0';
    size_t len = 0;
    len = osom_names_append(buf, 32, len, "alpha");
    len = osom_names_append(buf, 32, len, "beta");
    CHECK(!strcmp(buf, "alpha, beta") && len == strlen(buf), "two names: '%s'", buf);
    for (int k = 0; k < 20; k++) len = osom_names_append(buf, 32, len, "a_rather_long_name");
    CHECK(len == strlen(buf) && len < 32, "stays inside 32: %zu '%s'", len, buf);
    CHECK(!strcmp(buf, "alpha, beta, ..."), "ends with '...': '%s'", buf);
    for (size_t i = 32; i < sizeof buf; i++) CHECK(buf[i] == 'Z', "byte %zu past the buffer untouched", i);
    /* a first name longer than the whole buffer */
    char small[8];
    len = osom_names_append(small, sizeof small, 0, "abcdefghijkl");
    CHECK(!strcmp(small, "...") && len == 3, "a long first name gives '...': '%s'", small);
    /* every prefix length: the list never passes cap - 1 */
    for (size_t cap = 4; cap < 24; cap++) {
        char b[24 + 4];
        memset(b, 'Z', sizeof b);
        b[0] = '\0';
        size_t l = 0;
        for (int k = 0; k < 10; k++) l = osom_names_append(b, cap, l, k % 2 ? "xy" : "abcde");
        CHECK(l == strlen(b) && l < cap, "cap %zu: length %zu", cap, l);
        for (size_t i = cap; i < sizeof b; i++) CHECK(b[i] == 'Z', "cap %zu: byte %zu untouched", cap, i);
    }
}

/* ---- small networks through the sim.h API ----------------------------------------- */

static int state_index(const osom_model *m, const char *name)
{
    for (int i = 0; i < osom_model_nstate(m); i++)
        if (!strcmp(osom_model_state_name(m, i), name)) return i;
    CHECK(0, "no state '%s'", name);
    return 0;
}

static int signal_index(const osom_model *m, const char *name)
{
    for (int i = 0; i < osom_model_nsignal(m); i++)
        if (!strcmp(osom_model_signal_name(m, i), name)) return i;
    CHECK(0, "no signal '%s'", name);
    return 0;
}

/* tank -> constant pump -> closed volume V at p0 */
static osom_model *pump_volume(double Q, double V, double p0, double beta, char *err)
{
    osom_model *m = osom_model_new();
    if (!m) return NULL;
    int ok = osom_model_set_fluid(m, "beta", beta, err) == 0;
    int tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    int vol = osom_model_add_node(m, "vol", 0, V, p0, err);
    int ports[2] = {tank, vol};
    int pump = osom_model_add_comp(m, "pump", "pump", ports, 2, NULL, 0, err);
    double zero = 0.0;
    ok = ok && tank >= 0 && vol >= 0 && pump >= 0;
    ok = ok && osom_model_set_param(m, pump, "q_nom", &Q, 1, err) == 0;
    ok = ok && osom_model_set_param(m, pump, "leakage", &zero, 1, err) == 0;
    ok = ok && osom_model_finalize(m, err) == 0;
    if (!ok) { osom_model_free(m); return NULL; }
    return m;
}

static void test_closed_volume(void)
{
    SECTION("pump into a closed volume");
    char err[OSOM_ERRLEN] = "";
    const double Q = 1e-3, V = 0.01, p0 = 10e5, beta = 1.6e9, t_end = 0.1, dt_out = 0.01;
    osom_model *m = pump_volume(Q, V, p0, beta, err);
    CHECK(m != NULL, "build: %s", err);
    if (!m) return;
    CHECK(osom_model_nstate(m) == 7, "states: vol.p, vol.v_comp, vol.e_comp, pump.volume, pump.leak_volume, "
          "pump.work, pump.loss_leak");
    int ip = state_index(m, "vol.p"), iv = state_index(m, "vol.v_comp"), iq = state_index(m, "pump.volume");
    CHECK(!strcmp(osom_model_state_unit(m, ip), "Pa"), "pressure unit");
    int ib = signal_index(m, "vol.beta");
    const char *names[] = {"BDF", "ADAMS", "Euler", "RK4"};
    int methods[] = {OSOM_BDF, OSOM_ADAMS, OSOM_EULER, OSOM_RK4};
    for (int k = 0; k < 4; k++) {
        osom_data *d = osom_data_new(m, err);
        CHECK(d != NULL, "data: %s", err);
        if (!d) continue;
        osom_solver_opts o;
        osom_solver_defaults(&o);
        o.method = methods[k];
        o.rtol = 1e-8;
        if (methods[k] >= OSOM_EULER) o.h = 1e-3;
        CHECK(osom_data_set_solver(d, &o, err) == 0, "set solver %s: %s", names[k], err);
        long n = osom_run_rows(d, t_end, dt_out);
        CHECK(n == 11, "%s: 11 rows for 0.1 s at 0.01 s", names[k]);
        int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m);
        double *rec = calloc((size_t)(n * w), sizeof(double));
        long nrows = 0;
        double t_fail = 0;
        int rc = osom_run(d, t_end, dt_out, rec, n, &nrows, &t_fail, err);
        CHECK(rc == 0 && nrows == n, "%s run: rc %d rows %ld: %s", names[k], rc, nrows, err);
        double worst = 0;
        for (long r = 0; r < nrows; r++) {
            double *row = rec + r * w;
            double t = row[0];
            CHECK_CLOSE(t, r * dt_out, 1e-12, 1e-15, "row time");
            double p = p0 + beta * Q * t / V;
            double e = fabs(row[1 + ip] - p) / p;
            if (e > worst) worst = e;
            CHECK_CLOSE(row[1 + iv], Q * t, 1e-6, 1e-15, "compressed volume = pumped volume");
            CHECK_CLOSE(row[1 + iq], Q * t, 1e-6, 1e-15, "pumped volume");
            CHECK_CLOSE(row[1 + osom_model_nstate(m) + ib], beta, 1e-12, 0, "beta signal");
        }
        CHECK(worst < 1e-7, "%s: p(t) = p0 + beta Q t / V, worst rel err %g", names[k], worst);
        CHECK_CLOSE(osom_data_time(d), t_end, 1e-15, 0, "time at the end");
        CHECK_CLOSE(osom_data_state(d)[ip], p0 + beta * Q * t_end / V, 1e-7, 0, "final state");
        long st[5];
        osom_data_stats(d, st);
        CHECK(st[0] > 0 && st[1] > 0, "%s stats counted: %ld steps %ld rhs", names[k], st[0], st[1]);
        if (methods[k] == OSOM_EULER) CHECK(st[0] == 100 && st[1] == 100, "Euler: 100 steps of 1 ms, got %ld", st[0]);
        if (methods[k] == OSOM_RK4) CHECK(st[0] == 100 && st[1] == 400, "RK4: 4 rhs per step, got %ld", st[1]);
        /* continue the run: the next row starts at the current time */
        rc = osom_run(d, 0.15, 0.025, rec, n, &nrows, &t_fail, err);
        CHECK(rc == 0 && nrows == 3, "%s second run: rc %d rows %ld", names[k], rc, nrows);
        CHECK_CLOSE(rec[0], 0.1, 1e-15, 0, "second run starts at t");
        CHECK_CLOSE(rec[(nrows - 1) * w], 0.15, 1e-15, 0, "second run ends at t_end");
        CHECK_CLOSE(rec[(nrows - 1) * w + 1 + ip], p0 + beta * Q * 0.15 / V, 1e-7, 0, "second run p(t)");
        free(rec);
        osom_data_free(d);
    }
    /* rows for an uneven span: a short last interval ends at t_end */
    osom_data *d = osom_data_new(m, err);
    CHECK(osom_run_rows(d, 0.105, 0.01) == 12, "short last interval gives one more row");
    CHECK(osom_run_rows(d, 0.0, 0.01) == 1, "zero span: one row");
    double rec2[12 * 16];
    long nr = 0;
    double tf = 0;
    CHECK(osom_run(d, 0.105, 0.01, rec2, 12, &nr, &tf, err) == 0 && nr == 12, "uneven run: %s", err);
    int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m);
    CHECK_CLOSE(rec2[11 * w], 0.105, 1e-15, 0, "last row at t_end");
    CHECK(rec2[10 * w] > 0.099 && rec2[10 * w] < 0.101, "previous row on the grid");
    /* a NULL record buffer just advances */
    CHECK(osom_run(d, 0.2, 0.05, NULL, 3, &nr, &tf, err) == 0 && nr == 3, "run without a record");
    CHECK_CLOSE(osom_data_state(d)[ip], p0 + beta * Q * 0.2 / V, 1e-7, 0, "state after an unrecorded run");
    osom_data_free(d);
    osom_model_free(m);
}

static void test_network_rhs(void)
{
    SECTION("network right-hand side");
    char err[OSOM_ERRLEN] = "";
    const double beta = 1.6e9;
    /* pump into a volume with an accumulator: (V/beta + C_acc) dp/dt = Q */
    osom_model *m = osom_model_new();
    int tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    int sup = osom_model_add_node(m, "supply", 0, 5e-3, 100e5, err);
    int pp[2] = {tank, sup}, pa[1] = {sup};
    int pump = osom_model_add_comp(m, "pump", "pump", pp, 2, NULL, 0, err);
    int acc = osom_model_add_comp(m, "accumulator", "acc", pa, 1, NULL, 0, err);
    double Q = 0.03, zero = 0.0, v0 = 0.2, ppre = 20e5, kap = 1.4;
    osom_model_set_param(m, pump, "q_nom", &Q, 1, err);
    osom_model_set_param(m, pump, "leakage", &zero, 1, err);
    osom_model_set_param(m, acc, "volume", &v0, 1, err);
    osom_model_set_param(m, acc, "p_pre", &ppre, 1, err);
    osom_model_set_param(m, acc, "kappa", &kap, 1, err);
    CHECK(osom_model_finalize(m, err) == 0, "finalize: %s", err);
    osom_data *d = osom_data_new(m, err);
    int n = osom_model_nstate(m);
    double *y = calloc((size_t)n, sizeof(double)), *dy = calloc((size_t)n, sizeof(double));
    double *sig = calloc((size_t)osom_model_nsignal(m) + 1, sizeof(double));
    osom_model_initial_state(m, y);
    int ip = state_index(m, "supply.p");
    double ps[] = {100e5, 150e5, 10e5};
    for (int i = 0; i < 3; i++) {
        y[ip] = ps[i];
        osom_rhs(d, 0.0, y, dy, sig);
        double c_acc = ps[i] > ppre ? -(ref_gas_volume(v0, ppre, kap, ps[i] * (1 + 1e-6)) -
                                        ref_gas_volume(v0, ppre, kap, ps[i] * (1 - 1e-6))) / (2e-6 * ps[i]) : 0.0;
        CHECK_CLOSE(dy[ip], Q / (5e-3 / beta + c_acc), 1e-6, 0, "accumulator node dp/dt at %g Pa", ps[i]);
        CHECK_CLOSE(dy[ip + 1], 5e-3 / beta * dy[ip], 1e-12, 0, "oil compressed in the line");
        CHECK_CLOSE(sig[signal_index(m, "acc.v_gas")], ref_gas_volume(v0, ppre, kap, ps[i]), 1e-12, 0, "gas volume signal");
    }
    /* a state far below zero pressure still gives a finite right-hand side */
    for (int i = 0; i < 3; i++) {
        double pneg[] = {-8e4, -1e6, -1e8};
        y[ip] = pneg[i];
        osom_rhs(d, 0.0, y, dy, sig);
        int fin = 1;
        for (int k = 0; k < n; k++) if (!isfinite(dy[k])) fin = 0;
        CHECK(fin && dy[ip] >= 0, "finite rhs at p = %g Pa (dp/dt = %g, dv_comp/dt = %g)", pneg[i], dy[ip], dy[ip + 1]);
    }
    /* rhs is pure: the same call twice gives the same answer and leaves the data alone */
    double t0 = osom_data_time(d), y0 = osom_data_state(d)[ip];
    osom_rhs(d, 0.0, y, dy, NULL);
    double a1 = dy[ip];
    osom_rhs(d, 0.0, y, dy, NULL);
    CHECK(dy[ip] == a1 && osom_data_time(d) == t0 && osom_data_state(d)[ip] == y0, "rhs is pure");
    free(y); free(dy); free(sig);
    osom_data_free(d);
    osom_model_free(m);

    /* cylinder chambers: dp_a/dt = -beta A_a v / (V_node + V0_a + A_a x) */
    m = osom_model_new();
    tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    int na = osom_model_add_node(m, "a", 0, 1e-3, 50e5, err);
    int nb = osom_model_add_node(m, "b", 0, 2e-3, 10e5, err);
    int nc = osom_model_add_node(m, "c", 0, 1e-3, 80e5, err);
    int nd = osom_model_add_node(m, "d", 0, 1e-3, 5e5, err);
    int sp = osom_model_add_node(m, "s", 0, 1e-3, 100e5, err);
    int pc1[2] = {na, nb}, pc2[2] = {nc, nd}, pcomp[2] = {sp, tank};
    int cyl = osom_model_add_comp(m, "cylinder", "cyl", pc1, 2, NULL, 0, err);
    int cyl2 = osom_model_add_comp(m, "cylinder", "cyl2", pc2, 2, NULL, 0, err);
    int lk[2] = {cyl, cyl2};
    int comp = osom_model_add_comp(m, "compensator", "comp", pcomp, 2, lk, 2, err);
    CHECK(comp >= 0, "compensator with two links: %s", err);
    double D = 0.3, dr = 0.1, S = 2.0, v0a = 0.004, v0b = 0.003;
    osom_model_set_param(m, cyl, "d_piston", &D, 1, err);
    osom_model_set_param(m, cyl, "d_rod", &dr, 1, err);
    osom_model_set_param(m, cyl, "stroke", &S, 1, err);
    osom_model_set_param(m, cyl, "v0_a", &v0a, 1, err);
    osom_model_set_param(m, cyl, "v0_b", &v0b, 1, err);
    double mpist = 50.0, fmod = OSOM_FRIC_VISCOUS, fb = 1000.0, fz = 0.0;
    osom_model_set_param(m, cyl, "m_piston", &mpist, 1, err);
    osom_model_set_param(m, cyl, "load", &fz, 1, err);
    osom_model_set_param(m, cyl, "friction_model", &fmod, 1, err);
    osom_model_set_param(m, cyl, "friction_b", &fb, 1, err);
    CHECK(osom_model_set_init(m, cyl, "x", 0.5, err) == 0, "init x");
    CHECK(osom_model_set_init(m, cyl, "v", 0.2, err) == 0, "init v");
    CHECK(osom_model_finalize(m, err) == 0, "finalize: %s", err);
    CHECK(osom_model_ninput(m) == 2 && osom_model_find_input(m, "cyl.f_ext") >= 0, "inputs: cyl.f_ext");
    CHECK(osom_model_find_input(m, "cyl.nope") == -1, "unknown input");
    d = osom_data_new(m, err);
    n = osom_model_nstate(m);
    y = calloc((size_t)n, sizeof(double));
    dy = calloc((size_t)n, sizeof(double));
    sig = calloc((size_t)osom_model_nsignal(m), sizeof(double));
    osom_model_initial_state(m, y);
    int ix = state_index(m, "cyl.x"), iv = state_index(m, "cyl.v");
    CHECK(y[ix] == 0.5 && y[iv] == 0.2, "initial-state overrides applied");
    osom_rhs(d, 0.0, y, dy, sig);
    double Aa = M_PI / 4 * D * D, Ab = M_PI / 4 * (D * D - dr * dr);
    double Va = 1e-3 + v0a + Aa * 0.5, Vb = 2e-3 + v0b + Ab * (S - 0.5);
    CHECK_CLOSE(dy[state_index(m, "a.p")], -beta * Aa * 0.2 / Va, 1e-12, 0, "chamber A compresses-out as x grows");
    CHECK_CLOSE(dy[state_index(m, "b.p")], beta * Ab * 0.2 / Vb, 1e-12, 0, "chamber B compresses");
    CHECK_CLOSE(sig[signal_index(m, "a.volume")], Va, 1e-12, 0, "node A volume signal");
    CHECK_CLOSE(sig[signal_index(m, "b.volume")], Vb, 1e-12, 0, "node B volume signal");
    CHECK_CLOSE(sig[signal_index(m, "comp.p_pilot")], 1e5 + 75e5, 1e-14, 0, "pilot = p_tank + max(40, 75) bar");
    double m_tot = 50.0;   /* piston mass, no load */
    /* absolute pressures: the 1 bar ambient acts on the rod area */
    CHECK_CLOSE(dy[iv], (50e5 * Aa - 10e5 * Ab - 1e5 * (Aa - Ab) - 1000.0 * 0.2 - m_tot * 9.81) / m_tot, 1e-10, 0,
                "piston acceleration (viscous b = 1000)");
    osom_data_set_input(d, osom_model_find_input(m, "cyl.f_ext"), 5e4);
    CHECK(osom_data_get_input(d, osom_model_find_input(m, "cyl.f_ext")) == 5e4, "input stored");
    double a0 = dy[iv];
    osom_rhs(d, 0.0, y, dy, NULL);
    CHECK_CLOSE(dy[iv] - a0, 5e4 / m_tot, 1e-8, 0, "f_ext enters the motion");
    y[state_index(m, "c.p")] = 200e5;
    osom_rhs(d, 0.0, y, NULL, sig);
    CHECK_CLOSE(sig[signal_index(m, "comp.p_pilot")], 1e5 + 195e5, 1e-14, 0, "pilot follows the other actuator");
    free(y); free(dy); free(sig);
    osom_data_free(d);
    osom_model_free(m);

    /* variable beta (eq. 6.4) at the node */
    m = osom_model_new();
    osom_model_set_fluid(m, "variable_beta", 1, err);
    tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    sup = osom_model_add_node(m, "vol", 0, 0.01, 30e5, err);
    int p3[2] = {tank, sup};
    pump = osom_model_add_comp(m, "pump", "pump", p3, 2, NULL, 0, err);
    osom_model_set_param(m, pump, "leakage", &zero, 1, err);
    CHECK(osom_model_finalize(m, err) == 0, "finalize: %s", err);
    d = osom_data_new(m, err);
    n = osom_model_nstate(m);
    y = calloc((size_t)n, sizeof(double));
    dy = calloc((size_t)n, sizeof(double));
    sig = calloc((size_t)osom_model_nsignal(m), sizeof(double));
    osom_model_initial_state(m, y);
    osom_rhs(d, 0.0, y, dy, sig);
    double bs = 1.0 / (1.0 / 200e9 + 1.0 / 1.6e9 + 3e-4 / (1.4 * 30e5));
    CHECK_CLOSE(sig[signal_index(m, "vol.beta")], bs, 1e-12, 0, "node beta = eq. 6.4");
    CHECK_CLOSE(dy[state_index(m, "vol.p")], bs * 0.03 / 0.01, 1e-12, 0, "dp/dt = beta(p) Q / V");
    free(y); free(dy); free(sig);
    osom_data_free(d);
    osom_model_free(m);

    /* controller -> valve43 link, reading the cylinder position */
    m = osom_model_new();
    tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    sp = osom_model_add_node(m, "s", 0, 1e-3, 150e5, err);
    na = osom_model_add_node(m, "a", 0, 1e-3, 50e5, err);
    nb = osom_model_add_node(m, "b", 0, 1e-3, 1e5, err);
    int pcy[2] = {na, nb}, pv[4] = {sp, tank, na, nb};
    cyl = osom_model_add_comp(m, "cylinder", "cyl", pcy, 2, NULL, 0, err);
    int lc[1] = {cyl};
    int ctrl = osom_model_add_comp(m, "controller", "ctrl", NULL, 0, lc, 1, err);
    int lv[1] = {ctrl};
    int valve = osom_model_add_comp(m, "valve43", "valve", pv, 4, lv, 1, err);
    CHECK(ctrl >= 0 && valve >= 0, "controller and valve: %s", err);
    double kp = 0.01;
    osom_model_set_param(m, ctrl, "kp", &kp, 1, err);
    osom_model_set_init(m, cyl, "x", 0.7, err);
    osom_model_set_init(m, ctrl, "r_f", 0.3, err);
    CHECK(osom_model_finalize(m, err) == 0, "finalize: %s", err);
    d = osom_data_new(m, err);
    n = osom_model_nstate(m);
    y = calloc((size_t)n, sizeof(double));
    dy = calloc((size_t)n, sizeof(double));
    sig = calloc((size_t)osom_model_nsignal(m), sizeof(double));
    osom_model_initial_state(m, y);
    osom_data_set_input(d, osom_model_find_input(m, "valve.u"), 1e-4);
    osom_rhs(d, 0.0, y, dy, sig);
    double u = 0.01 * (0.3 - 0.0);   /* r_f = 0.3, y_f = x_init = 0 */
    CHECK_CLOSE(sig[signal_index(m, "ctrl.u")], u, 1e-14, 0, "controller command");
    CHECK_CLOSE(sig[signal_index(m, "valve.u")], u + 1e-4, 1e-14, 0, "valve reads the controller plus its input");
    CHECK_CLOSE(dy[state_index(m, "ctrl.y_f")], (0.7 - 0.0) / 0.01, 1e-12, 0, "controller measures the cylinder position");
    CHECK_CLOSE(sig[signal_index(m, "valve.q_pa")], ref_orifice(0.9, u + 1e-4, 100e5, 870.0), 1e-6, 0, "P->A through the commanded area");
    free(y); free(dy); free(sig);
    osom_data_free(d);
    osom_model_free(m);
}

/* a stiff poppet rig: pump Q into a volume V guarded by the relief valve
 * (Table 6.1); quiet = 1 starts the disc at rest on its seat bumper and
 * removes the disc damping, so the run is smooth until the valve cracks and
 * then chatters (hard work for the solver).                                  */
static osom_model *relief_rig_q(double V, double Q, int quiet, char *err)
{
    osom_model *m = osom_model_new();
    int tank = osom_model_add_node(m, "tank", 1, 0.0, 1e5, err);
    int line = osom_model_add_node(m, "line", 0, V, 1e5, err);
    int p[2] = {tank, line}, r[2] = {line, tank};
    int pump = osom_model_add_comp(m, "pump", "pump", p, 2, NULL, 0, err);
    int rv = osom_model_add_comp(m, "relief_valve", "relief", r, 2, NULL, 0, err);
    double zero = 0.0;
    osom_model_set_param(m, pump, "q_nom", &Q, 1, err);
    osom_model_set_param(m, pump, "leakage", &zero, 1, err);
    if (quiet && rv >= 0) {
        const osom_comp_type *T = &osom_type_relief_valve;
        double k = T->params[osom_param_index(T, "k_spring")].def;
        double x0 = T->params[osom_param_index(T, "x0")].def;
        double ks = T->params[osom_param_index(T, "k_stop")].def;
        /* at rest on the seat: spring preload k (x0 + x) = bumper k_stop (-x) */
        osom_model_set_init(m, rv, "x", -k * x0 / (k + ks), err);
        osom_model_set_param(m, rv, "damping", &zero, 1, err);
    }
    if (rv < 0 || osom_model_finalize(m, err)) { osom_model_free(m); return NULL; }
    return m;
}

static osom_model *relief_rig(char *err) { return relief_rig_q(0.02, 0.1, 0, err); }

/* rows [0, nrows) on the dt_out grid from t0 and finite, nothing after */
static int rows_ok(const double *rec, long nrows, int w, double t0, double dt_out)
{
    for (long r = 0; r < nrows; r++) {
        if (!close_to(rec[r * w], t0 + r * dt_out, 1e-12, 1e-15)) return 0;
        for (int k = 0; k < w; k++) if (!isfinite(rec[r * w + k])) return 0;
    }
    return isnan(rec[nrows * w]);
}

/* a poll that asks to stop on its k-th call */
typedef struct { int calls, stop_at; } poll_count;
static int poll_after(void *ctx)
{
    poll_count *pc = ctx;
    return ++pc->calls >= pc->stop_at;
}

static void test_run_poll(void)
{
    SECTION("the run's poll stops it at its last completed step");
    char err[OSOM_ERRLEN] = "";
    osom_model *m = relief_rig(err);
    CHECK(m != NULL, "relief rig: %s", err);
    if (!m) return;
    int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m), ns = osom_model_nstate(m);
    double t_end = 1.0, dt_out = 1e-3;
    for (int method = 0; method < 3; method++) {      /* BDF, RK4, MRI */
        osom_data *d = osom_data_new(m, err);
        osom_solver_opts o;
        osom_solver_defaults(&o);
        o.method = method == 0 ? OSOM_BDF : method == 1 ? OSOM_RK4 : OSOM_MRI;
        o.h = method == 1 ? 1e-6 : 1e-5;          /* BDF, MRI: a max step, so the run lasts */
        CHECK(osom_data_set_solver(d, &o, err) == 0, "solver: %s", err);
        long n = osom_run_rows(d, t_end, dt_out), nrows = 0;
        double *rec = malloc((size_t)(n * w) * sizeof(double)), t_fail = -1;
        poll_count pc = {0, 2};                   /* stop on the second poll, >= 2 ms in */
        osom_data_set_poll(d, poll_after, &pc);
        int rc = osom_run(d, t_end, dt_out, rec, n, &nrows, &t_fail, err);
        CHECK(rc == -1 && strstr(err, "interrupted"), "method %d: the poll stops the run: rc %d: %s", method, rc, err);
        CHECK(pc.calls == 2, "method %d: no poll after the stop: %d calls", method, pc.calls);
        double t_i = osom_data_time(d);
        int finite = 1;
        for (int k = 0; k < ns; k++) finite &= isfinite(osom_data_state(d)[k]) != 0;
        CHECK(nrows >= 1 && nrows < n && t_i >= rec[(nrows - 1) * w] && t_i < t_end && finite,
              "method %d: %ld rows, stopped at t = %g s", method, nrows, t_i);
        /* a following run continues from there without the poll */
        osom_data_set_poll(d, NULL, NULL);
        long n2 = osom_run_rows(d, t_i + 0.01, dt_out);
        rc = osom_run(d, t_i + 0.01, dt_out, rec, n2, &nrows, &t_fail, err);
        CHECK(rc == 0 && nrows == n2 && rec[0] == t_i, "method %d: the run continues: %s", method, err);
        free(rec);
        osom_data_free(d);
    }
    osom_model_free(m);
}

static void test_run_failure(void)
{
    SECTION("forced solver failure");
    char err[OSOM_ERRLEN] = "";
    osom_model *m = relief_rig(err);
    CHECK(m != NULL, "relief rig: %s", err);
    if (!m) return;
    osom_data *d = osom_data_new(m, err);
    double t_end = 1.0, dt_out = 1e-3;
    long n = osom_run_rows(d, t_end, dt_out);
    int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m);
    double *rec = malloc((size_t)(n * w) * sizeof(double));
    for (long i = 0; i < n * w; i++) rec[i] = NAN;
    /* a full run first, for reference */
    long nrows = 0;
    double t_fail = -1;
    int rc = osom_run(d, t_end, dt_out, rec, n, &nrows, &t_fail, err);
    CHECK(rc == 0 && nrows == n, "reference run: %s", err);
    int ip = state_index(m, "line.p");
    double p_end = rec[(n - 1) * w + 1 + ip];
    CHECK(p_end > 140e5 && p_end < 175e5, "relief valve holds the line near 150 bar: %g", p_end);
    osom_data_free(d);

    /* max_steps tiny: it cannot even finish the first interval */
    d = osom_data_new(m, err);
    osom_solver_opts o;
    osom_solver_defaults(&o);
    o.max_steps = 5;
    CHECK(osom_data_set_solver(d, &o, err) == 0, "max_steps 5 accepted");
    for (long i = 0; i < n * w; i++) rec[i] = NAN;
    nrows = -1;
    t_fail = -1;
    err[0] = 0;
    rc = osom_run(d, t_end, dt_out, rec, n, &nrows, &t_fail, err);
    CHECK(rc == -1, "run with max_steps 5 fails");
    CHECK(nrows == 1, "only the initial row is written: %ld", nrows);
    CHECK(strstr(err, "CVODE") && strstr(err, "t =") && strstr(err, "TOO_MUCH_WORK"), "message says what and where: %s", err);
    CHECK(t_fail > 0 && t_fail < dt_out, "t_fail %g inside the first interval", t_fail);
    CHECK(rows_ok(rec, nrows, w, 0.0, dt_out), "the initial row is complete, nothing after");
    CHECK_CLOSE(osom_data_time(d), t_fail, 1e-12, 0, "data stops where the solver failed");
    osom_data_free(d);
    osom_model_free(m);

    /* a failure in mid-run: smooth until the valve cracks at ~150 bar, then too much work */
    const double V = 0.2, Q = 0.01, beta = 1.6e9;
    m = relief_rig_q(V, Q, 1, err);
    CHECK(m != NULL, "quiet relief rig: %s", err);
    if (!m) { free(rec); return; }
    ip = state_index(m, "line.p");
    d = osom_data_new(m, err);
    osom_solver_defaults(&o);
    o.max_steps = 300;
    osom_data_set_solver(d, &o, err);
    t_end = 0.5;
    dt_out = 0.01;
    n = osom_run_rows(d, t_end, dt_out);
    for (long i = 0; i < n * w; i++) rec[i] = NAN;
    err[0] = 0;
    rc = osom_run(d, t_end, dt_out, rec, n, &nrows, &t_fail, err);
    double t_crack = (150e5 + 1e5 - 1e5) * V / (beta * Q);   /* p0 + beta Q t / V reaches p_crack */
    printf("forced failure: %ld of %ld rows written, t_fail = %g s (valve cracks at %g s): %s\n",
           nrows, n, t_fail, t_crack, err);
    CHECK(rc == -1, "run with max_steps 300 fails once the valve chatters");
    CHECK(nrows > 1 && nrows < n, "rows written reported: %ld of %ld", nrows, n);
    CHECK(rows_ok(rec, nrows, w, 0.0, dt_out), "the rows before the failure are complete and on the grid");
    CHECK(t_fail >= rec[(nrows - 1) * w] && t_fail < rec[(nrows - 1) * w] + dt_out,
          "t_fail %g inside the failing interval after %g", t_fail, rec[(nrows - 1) * w]);
    CHECK(t_fail > 0.9 * t_crack, "it fails at the valve, t_fail = %g", t_fail);
    int lin = 1;
    for (long r = 0; r < nrows; r++) {
        double t = rec[r * w];
        if (t < 0.95 * t_crack && !close_to(rec[r * w + 1 + ip], 1e5 + beta * Q * t / V, 1e-5, 1.0)) lin = 0;
    }
    CHECK(lin, "before cracking the rows follow p0 + beta Q t / V");
    CHECK_CLOSE(osom_data_time(d), t_fail, 1e-12, 0, "data stops where the solver failed");
    /* recover: ordinary settings continue from where it stopped */
    osom_solver_defaults(&o);
    CHECK(osom_data_set_solver(d, &o, err) == 0, "reset solver");
    double t_now = osom_data_time(d);
    long n2 = osom_run_rows(d, t_end, dt_out);
    rc = osom_run(d, t_end, dt_out, rec, n2, &nrows, &t_fail, err);
    CHECK(rc == 0 && nrows == n2, "recovered run from t = %g: %s", t_now, err);
    CHECK_CLOSE(rec[0], t_now, 1e-15, 0, "recovered run starts where the failure left it");
    double p_rec = rec[(nrows - 1) * w + 1 + ip];
    CHECK(p_rec > 140e5 && p_rec < 175e5, "recovered run: relief valve holds ~150 bar: %g", p_rec);
    free(rec);
    osom_data_free(d);
    osom_model_free(m);

    /* fixed-step divergence is reported the same way */
    m = relief_rig(err);
    d = osom_data_new(m, err);
    osom_solver_defaults(&o);
    o.method = OSOM_EULER;
    o.h = 1e-2;                   /* far beyond the poppet's stability limit */
    osom_data_set_solver(d, &o, err);
    long n3 = osom_run_rows(d, 5.0, 0.05);
    rec = malloc((size_t)(n3 * w) * sizeof(double));
    err[0] = 0;
    rc = osom_run(d, 5.0, 0.05, rec, n3, &nrows, &t_fail, err);
    CHECK(rc == -1 && nrows >= 1 && nrows < n3 && strstr(err, "Euler"), "Euler divergence reported: rc %d rows %ld: %s", rc, nrows, err);
    free(rec);
    osom_data_free(d);
    osom_model_free(m);
}

static void test_shared_model(void)
{
    SECTION("data sharing one model");
    char err[OSOM_ERRLEN] = "";
    osom_model *m = relief_rig(err);
    if (!m) { CHECK(0, "relief rig: %s", err); return; }
    osom_data *a = osom_data_new(m, err), *b = osom_data_new(m, err);
    int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m);
    double ra[11 * 32], rb[11 * 32];
    CHECK(w <= 32, "row width");
    long na, nb;
    double tf;
    /* interleave the two: each must give what it would alone */
    int rc = osom_run(a, 0.05, 0.01, ra, 11, &na, &tf, err);
    rc |= osom_run(b, 0.02, 0.01, rb, 11, &nb, &tf, err);
    rc |= osom_run(b, 0.05, 0.01, rb, 11, &nb, &tf, err);
    CHECK(rc == 0, "runs: %s", err);
    int ip = state_index(m, "line.p");
    CHECK_CLOSE(rb[(nb - 1) * w + 1 + ip], ra[(na - 1) * w + 1 + ip], 1e-6, 0, "two data on one model agree");
    osom_data_free(a);
    osom_data_free(b);
    osom_model_free(m);
}

/* several data on one model, each in its own thread (sim.h promises this):
 * every thread must reproduce the single-threaded run bit for bit */
typedef struct { const osom_model *m; double rec[51 * 32]; long n; int rc; } thread_job;

static void *thread_run(void *arg)
{
    thread_job *j = arg;
    char err[OSOM_ERRLEN];
    double tf;
    osom_data *d = osom_data_new(j->m, err);
    if (!d) { j->rc = -1; return NULL; }
    j->rc = osom_run(d, 0.5, 0.01, j->rec, 51, &j->n, &tf, err);
    osom_data_free(d);
    return NULL;
}

static void test_threads(void)
{
    SECTION("data sharing one model in threads");
    char err[OSOM_ERRLEN] = "";
    osom_model *m = relief_rig(err);
    if (!m) { CHECK(0, "relief rig: %s", err); return; }
    int w = 1 + osom_model_nstate(m) + osom_model_nsignal(m);
    CHECK(w <= 32, "row width");
    static thread_job ref, jobs[4];
    ref.m = m;
    thread_run(&ref);
    CHECK(ref.rc == 0 && ref.n == 51, "reference run");
    pthread_t th[4];
    for (int i = 0; i < 4; i++) { jobs[i].m = m; pthread_create(&th[i], NULL, thread_run, &jobs[i]); }
    for (int i = 0; i < 4; i++) pthread_join(th[i], NULL);
    for (int i = 0; i < 4; i++) {
        CHECK(jobs[i].rc == 0 && jobs[i].n == ref.n, "thread %d ran", i);
        CHECK(memcmp(jobs[i].rec, ref.rec, (size_t)(ref.n * w) * sizeof(double)) == 0,
              "thread %d reproduces the single-threaded run bit for bit", i);
    }
    osom_model_free(m);
}

static void test_many(void)
{
    SECTION("1000 models");
    char err[OSOM_ERRLEN] = "";
    int ok = 1;
    for (int i = 0; i < 1000; i++) {
        osom_model *m = (i % 2) ? relief_rig(err) : pump_volume(1e-3 * (1 + i % 7), 0.01, 1e5, 1.6e9, err);
        if (!m) { ok = 0; break; }
        osom_data *d = osom_data_new(m, err);
        if (!d) { ok = 0; osom_model_free(m); break; }
        if (i % 10 == 0) {          /* every tenth also builds and uses a solver */
            osom_solver_opts o;
            osom_solver_defaults(&o);
            o.method = (i % 20 == 0) ? OSOM_BDF : OSOM_RK4;
            o.h = 1e-4;
            osom_data_set_solver(d, &o, err);
            long nr;
            double tf;
            if (osom_run(d, 2e-3, 1e-3, NULL, 3, &nr, &tf, err)) ok = 0;
            if (i % 20 == 0) {       /* switch method: frees and rebuilds the CVODE block */
                o.method = OSOM_ADAMS;
                osom_data_set_solver(d, &o, err);
                if (osom_run(d, 4e-3, 1e-3, NULL, 3, &nr, &tf, err)) ok = 0;
            }
        }
        osom_data_free(d);
        osom_model_free(m);
    }
    CHECK(ok, "1000 model+data pairs built, run and freed: %s", err);
    /* a model that fails to finalize is freed cleanly too */
    for (int i = 0; i < 10; i++) {
        osom_model *m = osom_model_new();
        int t = osom_model_add_node(m, "tank", 1, 0, 1e5, err);
        int l = osom_model_add_node(m, "l", 0, 1e-3, 1e5, err);
        int p[2] = {t, l};
        int c = osom_model_add_comp(m, "check_valve", "cv", p, 2, NULL, 0, err);
        double v = 0.5e5;
        osom_model_set_param(m, c, "p_open", &v, 1, err);
        CHECK(osom_model_finalize(m, err) == -1, "finalize fails");
        osom_model_free(m);
    }
    osom_model_free(NULL);
    osom_data_free(NULL);
}


/* ---- the paced run: an out-of-memory for its records ------------------------------------ */

/* osom_live_realloc's stand-in: realloc until call fail_from, then NULL (the
 * records' first two reallocations are the start's, rows then lags; the
 * next, at 1024 rows, the frame 1024's).  With stop_in_hook, the failing call
 * first has another thread stop the run and waits until the stop is under way: the
 * out-of-memory then falls within the stop.                                */
static struct {
    int calls, fail_from, stop_in_hook, stop_rc;
    osom_live *L;
    pthread_t stopper;
} oom;

static void *oom_stopper(void *arg)
{
    (void)arg;
    char e[OSOM_ERRLEN];
    oom.stop_rc = osom_live_stop(oom.L, e);
    return NULL;
}

static void *oom_realloc(void *p, size_t n)
{
    if (++oom.calls < oom.fail_from) return realloc(p, n);
    if (oom.stop_in_hook == 1) {
        oom.stop_in_hook = 2;
        pthread_create(&oom.stopper, NULL, oom_stopper, NULL);
        struct timespec ms = {0, 10000000L};    /* until its stop is under way (the halt set), 5 s at most */
        for (int i = 0; i < 500 && !osom_live_stopping(oom.L); i++) nanosleep(&ms, NULL);
    }
    return NULL;
}

static void test_live_out_of_memory(void)
{
    SECTION("the paced run: no memory for a frame's record leaves the Simulator at the last frame");
    char err[OSOM_ERRLEN] = "";
    osom_model *m = pump_volume(1e-3, 1e-3, 1e5, 1e9, err);
    CHECK(m != NULL, "pump volume: %s", err);
    if (!m) return;
    int ns = osom_model_nstate(m), w = 1 + ns + osom_model_nsignal(m);
    /* fail_from 3: the rows' realloc fails; 4: the lags'; 3 with a stop: within the stop */
    const int cases[3][2] = {{3, 0}, {4, 0}, {3, 1}};
    for (int c = 0; c < 3; c++) {
        osom_data *d = osom_data_new(m, err);
        osom_live_opts o = {.speed = 100, .fps = 1000, .t_end = INFINITY, .queue = 4, .paused = 1};
        memset(&oom, 0, sizeof oom);
        oom.fail_from = cases[c][0];
        oom.stop_in_hook = cases[c][1];
        osom_live_realloc = oom_realloc;
        osom_live *L = d ? osom_live_start(d, &o, err) : NULL;
        CHECK(L != NULL, "case %d: started: %s", c, err);
        if (!L) { osom_live_realloc = realloc; osom_data_free(d); continue; }
        oom.L = L;
        osom_live_resume(L);
        osom_live_stats st;
        struct timespec t0, t1;                 /* 1024 frames: 10 ms of wall time at 100x; 60 s allowed */
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (;;) {
            osom_live_stats_get(L, &st);
            clock_gettime(CLOCK_MONOTONIC, &t1);
            if (!st.running || t1.tv_sec - t0.tv_sec > 60) break;
            osom_live_wait(L, st.frames, 0.1);
        }
        osom_live_stats_get(L, &st);
        if (oom.stop_in_hook == 2) pthread_join(oom.stopper, NULL);   /* the hook started it */
        int rc = osom_live_stop(L, err);
        long nrows;
        const double *rows = osom_live_rows(L, &nrows);
        const double *last = rows + (size_t)(nrows - 1) * w;
        if (cases[c][1])
            CHECK(oom.stop_rc == 0 && rc == 0, "case %d: a stop drops the frame it cannot keep: rc %d, %d", c,
                  oom.stop_rc, rc);
        else
            CHECK(rc == -1 && strstr(err, "out of memory") != NULL, "case %d: the failure said: rc %d: %s", c, rc, err);
        CHECK(!st.running && nrows == 1024 && st.frames == 1023, "case %d: %ld rows, %ld frames", c, nrows, st.frames);
        CHECK(osom_data_time(d) == last[0] && memcmp(osom_data_state(d), last + 1, (size_t)ns * sizeof(double)) == 0,
              "case %d: the Simulator at the last frame, t = %.6g s (records end at %.6g s)", c, osom_data_time(d), last[0]);
        osom_live_free(L);
        osom_live_realloc = realloc;
        osom_data_free(d);
    }
    osom_model_free(m);
}

int main(void)
{
    test_param_layout();
    test_names_append();
    test_builder_errors();
    test_closed_volume();
    test_network_rhs();
    test_run_failure();
    test_run_poll();
    test_shared_model();
    test_threads();
    test_many();
    test_live_out_of_memory();
    return check_summary();
}
