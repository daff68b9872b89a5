/* test_fmu.c - C unit tests of the FMU library (csrc/fmu/, describe.c) through
 * its FMI 2.0 and 3.0 APIs, as a host calls them; run under ASan by .ci/asan.sh. */
/* A drained volume (a 20 bar node emptied through an orifice to the tank) is
 * described as osom.fmu writes it; the FMU's steps must give the states of
 * osom_run on the model osom_desc_build makes of the same text, bit for bit
 * (with a parameter changed through SetReal too); FMU states round-trip; bad
 * calls get an error status and a logged message; every prefix of the text
 * and seeded random damage to it fail to instantiate or run cleanly, never
 * crash.  A vessel on DP in one wave with a BEM database (the hydro record)
 * in its text: a tunable parameter set between steps acts as
 * osom_data_tune_param does in osom_run, bit for bit; fixed ones and bad
 * values are refused naming them; the FMU state brings the tunable one
 * back; its text damaged as the first.  The last line printed is "N passed,
 * M failed".                                                                */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmi2Functions.h>
#include <fmi3Functions.h>
#include "core/describe.h"
#include "core/sim.h"

#define CHECK_SEED 0x6a09e667f3bcc909ull
#include "check.h"

static const char *TEXT_BODY =
    "case drained\n"
    "solver bdf 1e-06 1.0 0.0 500000 auto 0.01\n"
    "fluid beta 1600000000.0\n"
    "node tank 1 0.0 100000.0\n"
    "node a 0 0.001 2000000.0\n"
    "comp orifice drain 2 1 0 0\n"
    "param area 1 1e-06\n"
    "end\n";

/* a vessel (hydro_model 1: the database below, 2 frequencies, 1 heading, no
 * memory) on DP in one wave; pos.n_set and pos.l_ref tunable, the rest fixed */
static const char *DP_BODY =
    "case dp\n"
    "solver bdf 1e-06 1.0 0.0 500000 auto 0.01\n"
    "comp vessel ship 0 1 1\n"
    "param mass 1 2350000.0\n"
    "param hydro_model 1 1.0\n"
    "comp dp pos 0 1 0\n"
    "param n_set 1 0.0\n"
    "param l_ref 1 50.0\n"
    "init psi_d 0.0\n"
    "sea 1 inf\n"
    "omega 0.8\n"
    "amplitude 0.5\n"
    "phase 0.3\n"
    "direction 0.2\n"
    "hydro 2 1 0 0\n"
    "omega 0.5 1.0\n"
    "heading 0.0\n"
    "exc_re 1e5 2e5 3e6 1e6 1e7 1e5 2e5 1e5 2e6 2e6 2e7 1e5\n"
    "exc_im 0 1e4 1e6 0 0 1e4 0 2e4 1e6 0 0 1e4\n"
    "added_mass_inf 1e5 0 0 0 0 0 0 1e6 0 0 0 0 0 0 2e6 0 0 0 0 0 0 1e8 0 0 0 0 0 0 1e9 0 0 0 0 0 0 1e9\n"
    "hydrostatic_stiffness 0 0 0 0 0 0 0 0 0 0 0 0 0 0 2e7 0 0 0 0 0 0 2e8 0 0 0 0 0 0 1e10 0 0 0 0 0 0 0\n"
    "rad_A\n"
    "rad_B\n"
    "rad_C\n"
    "end\n";

static char dir[64], res_dir[96], res_file[128], uri[160];
static char text[1024], dp_text[4096];
static int n_logged_errors;
static char last_msg[2048];

static void logger2(fmi2ComponentEnvironment env, fmi2String inst, fmi2Status st, fmi2String cat, fmi2String msg, ...)
{
    (void)env; (void)inst; (void)cat;
    if (st == fmi2Error) n_logged_errors++;
    va_list ap;
    va_start(ap, msg);
    vsnprintf(last_msg, sizeof last_msg, msg, ap);
    va_end(ap);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status st, fmi3String cat, fmi3String msg)
{
    (void)env; (void)cat;
    if (st == fmi3Error) n_logged_errors++;
    snprintf(last_msg, sizeof last_msg, "%s", msg);
}

static const fmi2CallbackFunctions CB = {logger2, NULL, NULL, NULL, NULL};

static void write_case(const char *t, size_t n)
{
    FILE *fp = fopen(res_file, "wb");
    if (!fp) { perror(res_file); exit(2); }
    fwrite(t, 1, n, fp);
    fclose(fp);
}

/* the text of body with its counts line into out (n bytes), as osom.fmu writes it */
static void make_text(const char *body, char *out, size_t n)
{
    char err[OSOM_ERRLEN], tmp[4096];
    snprintf(tmp, sizeof tmp, "osom-case 1\ntoken {T}\n%s", body);
    osom_desc *c = osom_desc_parse(tmp, err);
    osom_model *m = c ? osom_desc_build(c, err) : NULL;
    if (!m) { fprintf(stderr, "the test's case does not build: %s\n", err); exit(2); }
    snprintf(out, n, "osom-case 1\ntoken {T}\ncounts %d %d %d\n%s", osom_model_nstate(m),
             osom_model_nsignal(m), osom_model_ninput(m), body);
    osom_model_free(m);
    osom_desc_free(c);
}

/* osom_run's states at t = k dt, k = 1..n, of the described model (area changed if > 0) */
static double *reference(int n, double dt, double area, int *nstate)
{
    char err[OSOM_ERRLEN];
    osom_desc *c = osom_desc_parse(text, err);
    if (area > 0) {
        for (int i = 0; i < osom_desc_nvalue(c); i++)
            if (!strcmp(osom_desc_value_name(c, i), "drain.area")) osom_desc_values(c)[i] = area;
    }
    osom_model *m = osom_desc_build(c, err);
    osom_data *d = osom_data_new(m, err);
    osom_data_set_solver(d, osom_desc_solver(c), err);
    int ns = *nstate = osom_model_nstate(m);
    double *y = malloc((size_t)n * ns * sizeof(double));
    long rows;
    double tf;
    for (int k = 1; k <= n; k++) {
        osom_run(d, k * dt, dt, NULL, 2, &rows, &tf, err);
        memcpy(y + (size_t)(k - 1) * ns, osom_data_state(d), (size_t)ns * sizeof(double));
    }
    osom_data_free(d);
    osom_model_free(m);
    osom_desc_free(c);
    return y;
}

/* the value reference of the first state: after the numbers and the inputs */
static int first_state(void)
{
    char err[OSOM_ERRLEN];
    osom_desc *c = osom_desc_parse(text, err);
    int ns, nsig, nin;
    osom_desc_counts(c, &ns, &nsig, &nin);
    int r = osom_desc_nvalue(c) + nin;
    osom_desc_free(c);
    return r;
}

static int value_ref_in(const char *t, const char *name)
{
    char err[OSOM_ERRLEN];
    osom_desc *c = osom_desc_parse(t, err);
    int r = -1;
    for (int i = 0; i < osom_desc_nvalue(c); i++)
        if (!strcmp(osom_desc_value_name(c, i), name)) r = i;
    osom_desc_free(c);
    return r;
}

static int value_ref(const char *name) { return value_ref_in(text, name); }

static void test_fmi2(void)
{
    SECTION("fmi2 run");
    const int n = 50;
    const double dt = 0.002;
    int ns;
    double *ref = reference(n, dt, 1e-8, &ns);
    write_case(text, strlen(text));
    fmi2Component c = fmi2Instantiate("a", fmi2CoSimulation, "{T}", uri, &CB, 0, 0);
    CHECK(c != NULL, "instantiates (%s)", last_msg);
    if (!c) return;
    fmi2ValueReference area = (fmi2ValueReference)value_ref("drain.area");
    double v = 0, a2 = 1e-8;
    CHECK(fmi2GetReal(c, &area, 1, &v) == fmi2OK && v == 1e-6, "the parameter reads its exported value %g", v);
    CHECK(fmi2SetupExperiment(c, 0, 0, 0.0, 0, 0) == fmi2OK, "setup");
    CHECK(fmi2EnterInitializationMode(c) == fmi2OK, "enter init");
    CHECK(fmi2SetReal(c, &area, 1, &a2) == fmi2OK, "set a parameter in init mode");
    CHECK(fmi2ExitInitializationMode(c) == fmi2OK, "exit init (%s)", last_msg);
    int errs = n_logged_errors;
    CHECK(fmi2SetReal(c, &area, 1, &a2) == fmi2Error && n_logged_errors == errs + 1 && strstr(last_msg, "drain.area"),
          "a fixed parameter after init is refused naming it (%s)", last_msg);
    fmi2ValueReference p = (fmi2ValueReference)first_state();       /* state 0: a.p */
    int same = 1;
    fmi2FMUstate st = NULL;
    double t = 0.0, p_mid = 0;
    for (int k = 1; k <= n; k++) {
        double tk = k * dt;
        if (fmi2DoStep(c, t, tk - t, 1) != fmi2OK) { same = 0; break; }
        t = tk;
        fmi2GetReal(c, &p, 1, &v);
        same &= v == ref[(size_t)(k - 1) * ns];
        if (k == n / 2) { fmi2GetFMUstate(c, &st); p_mid = v; }
    }
    CHECK(same, "the FMU's pressures are osom_run's bit for bit");
    /* the closed form: (V/beta) dp/dt = -Cd A sqrt(2 (p - p_t)/rho), so sqrt(p - p_t) falls
     * linearly at beta Cd A sqrt(2/rho) / (2 V); the laminar blend of the orifice law
     * (dp_lam = 1e3 Pa) moves it by (dp_lam/dp)^2/4 < 1e-7, the solver by ~rtol = 1e-6 */
    double k = 1.6e9 * 0.7 * a2 * sqrt(2.0 / 870.0) / (2.0 * 0.001), u = sqrt(2e6 - 1e5) - k * n * dt;
    CHECK_CLOSE(v, 1e5 + u * u, 1e-5, 0.0, "the drained pressure at %g s against the closed form", n * dt);
    SECTION("fmi2 state");
    size_t size = 0;
    CHECK(st && fmi2SerializedFMUstateSize(c, st, &size) == fmi2OK && size > 0, "state size %zu", size);
    fmi2Byte *buf = malloc(size);
    CHECK(fmi2SerializeFMUstate(c, st, buf, size) == fmi2OK, "serialise");
    fmi2FMUstate back = NULL;
    CHECK(fmi2DeSerializeFMUstate(c, buf, size, &back) == fmi2OK, "deserialise");
    CHECK(fmi2SetFMUstate(c, back) == fmi2OK, "restore");
    fmi2Real tl = -1;
    CHECK(fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &tl) == fmi2OK && tl == (n / 2) * dt, "restored time %g", tl);
    CHECK(fmi2GetReal(c, &p, 1, &v) == fmi2OK && v == p_mid, "restored pressure %g", v);
    buf[3] ^= 0x55;
    fmi2FMUstate junk = NULL;
    errs = n_logged_errors;
    CHECK(fmi2DeSerializeFMUstate(c, buf, size, &junk) == fmi2Error && !junk && n_logged_errors == errs + 1,
          "a damaged serialised state is refused");
    CHECK(fmi2DeSerializeFMUstate(c, buf, 3, &junk) == fmi2Error, "a short one too");
    free(buf);
    fmi2FreeFMUstate(c, &st);
    fmi2FreeFMUstate(c, &back);
    SECTION("fmi2 errors");
    CHECK(fmi2DoStep(c, t + 1.0, dt, 1) == fmi2Error && strstr(last_msg, "communication point"),
          "a step from another time is refused (%s)", last_msg);
    CHECK(fmi2DoStep(c, (n / 2) * dt, -dt, 1) == fmi2Error, "a negative step is refused");
    fmi2ValueReference bad = 100000;
    CHECK(fmi2GetReal(c, &bad, 1, &v) == fmi2Error, "an unknown value reference is refused");
    fmi2Integer iv;
    CHECK(fmi2GetInteger(c, &bad, 1, &iv) == fmi2Error && fmi2GetInteger(c, &bad, 0, &iv) == fmi2OK,
          "no Integer variables (none asked is fine)");
    CHECK(fmi2GetReal(c, NULL, 1, &v) == fmi2Error && fmi2SetReal(c, &area, 1, NULL) == fmi2Error &&
          fmi2GetReal(c, NULL, 0, NULL) == fmi2OK, "NULL arrays with values asked are refused (%s)", last_msg);
    /* FMU state pointers that are not live are looked up, never read (ASan sees any read) */
    fmi2FMUstate s1 = NULL, dead, stale = (fmi2FMUstate)&iv;
    CHECK(fmi2GetFMUstate(c, &s1) == fmi2OK && s1, "a state");
    dead = s1;
    CHECK(fmi2FreeFMUstate(c, &s1) == fmi2OK && !s1, "freed");
    CHECK(fmi2FreeFMUstate(c, &dead) == fmi2Error && fmi2SetFMUstate(c, dead) == fmi2Error &&
          fmi2SerializedFMUstateSize(c, dead, &size) == fmi2Error && fmi2GetFMUstate(c, &stale) == fmi2Error &&
          strstr(last_msg, "pass a NULL one"), "a freed state and an uninitialised pointer are refused (%s)", last_msg);
    CHECK(fmi2GetFMUstate(c, &s1) == fmi2OK, "a state left to its instance (freed with it: no leak)");
    CHECK(fmi2Reset(c) == fmi2OK && fmi2GetReal(c, &area, 1, &v) == fmi2OK && v == 1e-6,
          "reset brings back the exported values");
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    CHECK(fmi2Instantiate("b", fmi2ModelExchange, "{T}", uri, &CB, 0, 0) == NULL, "no model exchange");
    CHECK(fmi2Instantiate("b", fmi2CoSimulation, "{other}", uri, &CB, 0, 0) == NULL &&
          strstr(last_msg, "different exports"), "another export's GUID is refused (%s)", last_msg);
    free(ref);
}

static void test_fmi3(void)
{
    SECTION("fmi3 run");
    const int n = 20;
    const double dt = 0.005;
    int ns;
    double *ref = reference(n, dt, 0, &ns);
    write_case(text, strlen(text));
    fmi3Instance c = fmi3InstantiateCoSimulation("a", "{T}", res_dir, 0, 0, 0, 0, NULL, 0, NULL, logger3, NULL);
    CHECK(c != NULL, "instantiates (%s)", last_msg);
    if (!c) return;
    CHECK(fmi3EnterInitializationMode(c, 0, 0, 0.0, 0, 0) == fmi3OK && fmi3ExitInitializationMode(c) == fmi3OK,
          "initialises (%s)", last_msg);
    fmi3ValueReference p = (fmi3ValueReference)first_state();
    double v, t = 0.0, last = -1;
    int same = 1;
    for (int k = 1; k <= n; k++) {
        fmi3Boolean ev, term, early;
        if (fmi3DoStep(c, t, k * dt - t, 1, &ev, &term, &early, &last) != fmi3OK) { same = 0; break; }
        t = k * dt;
        fmi3GetFloat64(c, &p, 1, &v, 1);
        same &= v == ref[(size_t)(k - 1) * ns] && last == t && !ev && !term && !early;
    }
    CHECK(same, "the FMU's pressures are osom_run's bit for bit, lastSuccessfulTime the step's end");
    CHECK(fmi3GetFloat64(c, &p, 1, &v, 2) == fmi3Error, "nValues must be nValueReferences");
    CHECK(fmi3EnterEventMode(c) == fmi3Error, "no event mode");
    fmi3Terminate(c);
    fmi3FreeInstance(c);
    CHECK(fmi3InstantiateModelExchange("b", "{T}", res_dir, 0, 0, NULL, logger3) == NULL, "no model exchange");
    free(ref);
}

/* the vessel on DP: pos.n_set moved to 5 m after 5 of 10 steps of 0.05 s */
static void test_tune(void)
{
    SECTION("tunable parameters");
    char err[OSOM_ERRLEN];
    const int n = 10, half = 5;
    const double dt = 0.05;
    osom_desc *dc = osom_desc_parse(dp_text, err);
    osom_model *m = dc ? osom_desc_build(dc, err) : NULL;
    osom_data *d = m ? osom_data_new(m, err) : NULL;
    CHECK(d != NULL, "the vessel on DP with a database builds (%s)", err);
    if (!d) { osom_model_free(m); osom_desc_free(dc); return; }
    osom_data_set_solver(d, osom_desc_solver(dc), err);
    const int ns = osom_model_nstate(m);
    double *ref = malloc((size_t)n * ns * sizeof(double));
    long rows;
    double tf;
    CHECK(osom_data_tune_param(d, m, 0, "mass", 2e6, err) == -1 && strstr(err, "ship.mass is fixed"),
          "osom_data_tune_param refuses a fixed parameter naming it (%s)", err);
    CHECK(osom_data_tune_param(d, m, 1, "bandwidth", 0.0, err) == -1 && strstr(err, "pos.bandwidth = 0"),
          "and a value out of its range (%s)", err);
    for (int k = 1; k <= n; k++) {
        if (k == half + 1) CHECK(osom_data_tune_param(d, m, 1, "n_set", 5.0, err) == 0, "n_set tuned (%s)", err);
        osom_run(d, k * dt, dt, NULL, 2, &rows, &tf, err);
        memcpy(ref + (size_t)(k - 1) * ns, osom_data_state(d), (size_t)ns * sizeof(double));
    }
    int nd = 0;
    while (nd < ns - 1 && strcmp(osom_model_state_name(m, nd), "pos.n_d")) nd++;
    /* the reference starts as t^3 (third order): 6e-6 m 0.25 s after the change */
    CHECK(ref[(size_t)(n - 1) * ns + nd] > 1e-6 && fabs(ref[(size_t)(half - 1) * ns + nd]) < 1e-9,
          "the set-point moved the reference north from the change on (%s %g m before, %g m after)",
          osom_model_state_name(m, nd), ref[(size_t)(half - 1) * ns + nd], ref[(size_t)(n - 1) * ns + nd]);
    osom_data_free(d);
    osom_model_free(m);
    osom_desc_free(dc);

    write_case(dp_text, strlen(dp_text));
    fmi2Component c = fmi2Instantiate("t", fmi2CoSimulation, "{T}", uri, &CB, 0, 0);
    CHECK(c != NULL, "instantiates (%s)", last_msg);
    if (!c) { free(ref); return; }
    fmi2SetupExperiment(c, 0, 0, 0.0, 0, 0);
    fmi2EnterInitializationMode(c);
    CHECK(fmi2ExitInitializationMode(c) == fmi2OK, "initialises (%s)", last_msg);
    fmi2ValueReference nset = (fmi2ValueReference)value_ref_in(dp_text, "pos.n_set");
    fmi2ValueReference lref = (fmi2ValueReference)value_ref_in(dp_text, "pos.l_ref");
    fmi2ValueReference mass = (fmi2ValueReference)value_ref_in(dp_text, "ship.mass");
    fmi2ValueReference psid = (fmi2ValueReference)value_ref_in(dp_text, "pos.init.psi_d");
    osom_desc *dd = osom_desc_parse(dp_text, err);
    int nsd, nsig, nin;
    osom_desc_counts(dd, &nsd, &nsig, &nin);
    fmi2ValueReference y0 = (fmi2ValueReference)(osom_desc_nvalue(dd) + nin);
    osom_desc_free(dd);
    fmi2FMUstate st = NULL;
    double t = 0.0, five = 5.0, zero = 0.0, neg = -1.0, v;
    int same = 1;
    for (int k = 1; k <= n; k++) {
        if (k == half + 1) {
            fmi2GetFMUstate(c, &st);
            int errs = n_logged_errors;
            CHECK(fmi2SetReal(c, &mass, 1, &five) == fmi2Error && strstr(last_msg, "ship.mass is fixed"),
                  "a fixed parameter between steps is refused naming it (%s)", last_msg);
            CHECK(fmi2SetReal(c, &psid, 1, &zero) == fmi2Error && strstr(last_msg, "pos.init.psi_d is fixed"),
                  "an initial value too, even unchanged (%s)", last_msg);
            CHECK(fmi2SetReal(c, &lref, 1, &neg) == fmi2Error && strstr(last_msg, "pos.l_ref = -1"),
                  "a tunable one out of range is refused naming it (%s)", last_msg);
            CHECK(n_logged_errors == errs + 3 && fmi2GetReal(c, &lref, 1, &v) == fmi2OK && v == 50.0,
                  "each logged, nothing changed (l_ref %g)", v);
            CHECK(fmi2SetReal(c, &nset, 1, &five) == fmi2OK, "a tunable one is set between steps (%s)", last_msg);
        }
        if (fmi2DoStep(c, t, k * dt - t, 1) != fmi2OK) { same = 0; break; }
        t = k * dt;
        for (int i = 0; i < ns; i++) {
            fmi2ValueReference r = y0 + (fmi2ValueReference)i;
            fmi2GetReal(c, &r, 1, &v);
            same &= v == ref[(size_t)(k - 1) * ns + i];
        }
    }
    CHECK(same, "the FMU's states are osom_run's with the same change, bit for bit");
    size_t size = 0;
    CHECK(st && fmi2SerializedFMUstateSize(c, st, &size) == fmi2OK, "state size %zu", size);
    fmi2Byte *buf = malloc(size ? size : 1);
    fmi2FMUstate back = NULL;
    CHECK(fmi2SerializeFMUstate(c, st, buf, size) == fmi2OK && fmi2DeSerializeFMUstate(c, buf, size, &back) == fmi2OK
          && fmi2SetFMUstate(c, back) == fmi2OK, "the state before the change round-trips and restores");
    CHECK(fmi2GetReal(c, &nset, 1, &v) == fmi2OK && v == 0.0, "the restored state brings n_set back (%g)", v);
    free(buf);
    fmi2FreeFMUstate(c, &st);
    fmi2FreeFMUstate(c, &back);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    free(ref);
}

/* every prefix and seeded random damage: an error or a clean run, never a crash or leak */
static void test_damage(const char *text)
{
    SECTION("damaged descriptions");
    size_t len = strlen(text);
    int refused = 0;
    for (size_t k = 0; k < len; k++) {
        write_case(text, k);
        fmi2Component c = fmi2Instantiate("d", fmi2CoSimulation, "{T}", uri, &CB, 0, 0);
        refused += c == NULL;
        fmi2FreeInstance(c);
    }
    /* a line cut within a number may still read (another number), but every prefix
     * before the whole 'end' line is cut short; the one without the last newline reads */
    CHECK(refused == (int)len - 1, "every prefix without the 'end' line is refused: %d of %zu", refused, len);
    int ran = 0, failed_cleanly = 0;
    char *buf = malloc(len + 1);
    for (int trial = 0; trial < 300; trial++) {
        memcpy(buf, text, len + 1);
        int hits = 1 + (int)urand(0, 3);
        for (int h = 0; h < hits; h++) buf[(size_t)urand(0, (double)len)] = (char)(int)urand(1, 256);
        write_case(buf, len);
        fmi2Component c = fmi2Instantiate("d", fmi2CoSimulation, "{T}", uri, &CB, 0, 0);
        if (!c) { failed_cleanly++; continue; }
        fmi2SetupExperiment(c, 0, 0, 0.0, 0, 0);
        fmi2EnterInitializationMode(c);
        if (fmi2ExitInitializationMode(c) == fmi2OK && fmi2DoStep(c, 0.0, 1e-3, 1) == fmi2OK) ran++;
        else failed_cleanly++;
        fmi2FreeInstance(c);
    }
    CHECK(ran + failed_cleanly == 300, "300 damaged texts: %d ran, %d refused", ran, failed_cleanly);
    free(buf);
    unlink(res_file);
    CHECK(fmi2Instantiate("d", fmi2CoSimulation, "{T}", uri, &CB, 0, 0) == NULL && strstr(last_msg, "cannot read"),
          "a missing description is refused (%s)", last_msg);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/osom_test_fmu_XXXXXX");
    if (!mkdtemp(dir)) { perror("mkdtemp"); return 2; }
    snprintf(res_dir, sizeof res_dir, "%s/resources/", dir);
    snprintf(res_file, sizeof res_file, "%scase.osom", res_dir);
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    if (mkdir(res_dir, 0700)) { perror(res_dir); return 2; }
    make_text(TEXT_BODY, text, sizeof text);
    make_text(DP_BODY, dp_text, sizeof dp_text);
    test_fmi2();
    test_fmi3();
    test_tune();
    test_damage(text);
    test_damage(dp_text);
    unlink(res_file);
    rmdir(res_dir);
    rmdir(dir);
    return check_summary();
}
