/* fmi2.c - osom as an FMI 2.0 co-simulation FMU: the fmi2* API over one
 * instance (instance.c), which reads the case from resources/case.osom; Real
 * variables and the String vtf, inputs held over a step, FMU state.
 * Every error goes to the host's logger with fmi2Error, never an abort.     */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <fmi2Functions.h>     /* third_party/fmi2, the standard's headers */
#include "instance.h"

typedef struct {
    fmi2CallbackFunctions cb;
    osom_fmu *f;
} fmi2_inst;

/* the message is the logger's format: ours with each % doubled, so a logger
 * that formats it and one that shows it as it is (no varargs, e.g. ctypes)
 * both read it as written                                                    */
static void log_fmi2(void *env, const char *instance, int error, const char *cat, const char *msg)
{
    const fmi2CallbackFunctions *cb = env;
    char esc[2 * 1300];
    size_t k = 0;
    for (const char *p = msg; *p && k + 2 < sizeof esc; p++) {
        if (*p == '%') esc[k++] = '%';
        esc[k++] = *p;
    }
    esc[k] = '\0';
    cb->logger(cb->componentEnvironment, instance, error ? fmi2Error : fmi2OK, cat, esc);
}

#define F(c) (((fmi2_inst *)(c))->f)
#define RC(x) ((x) ? fmi2Error : fmi2OK)

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[])
{
    (void)n; (void)cats;
    if (!c) return fmi2Error;
    osom_fmu_set_logging(F(c), on);
    return fmi2OK;
}

/* the path of a file:// URI, percent-decoded */
static char *uri_path(const char *uri)
{
    if (!uri) return NULL;
    const char *p = uri;
    if (!strncmp(p, "file://", 7)) {
        p += 7;
        if (!strncmp(p, "localhost/", 10)) p += 9;
    } else if (!strncmp(p, "file:", 5)) {
        p += 5;
    }
    size_t n = strlen(p), k = 0;
    char *out = malloc(n + 1);
    if (!out) return NULL;
    for (size_t i = 0; i < n; i++) {
        unsigned h;
        if (p[i] == '%' && i + 2 < n && sscanf(p + i + 1, "%2x", &h) == 1) { out[k++] = (char)h; i += 2; }
        else out[k++] = p[i];
    }
    out[k] = '\0';
    return out;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging)
{
    (void)visible;
    if (!cb || !cb->logger) return NULL;
    fmi2_inst *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->cb = *cb;
    if (type != fmi2CoSimulation) {
        log_fmi2(&c->cb, name ? name : "osom", 1, "logStatusError", "this FMU is for co-simulation only (no model exchange)");
        free(c);
        return NULL;
    }
    const char *why = !resources || !*resources
        ? "no resource location given (fmuResourceLocation is NULL or empty): the FMU reads its case from its "
          "resources folder" : NULL;
    char msg[1300];
    if (!why && strncmp(resources, "file:", 5) && strstr(resources, "://")) {     /* http://, ... */
        snprintf(msg, sizeof msg, "fmuResourceLocation = %.1000s is not a file URI: the FMU reads its case from its "
                 "resources folder (file:///...)", resources);
        why = msg;
    }
    if (why) {
        log_fmi2(&c->cb, name ? name : "osom", 1, "logStatusError", why);
        free(c);
        return NULL;
    }
    char *dir = uri_path(resources);
    c->f = osom_fmu_new(name, dir ? dir : "", guid, log_fmi2, &c->cb, logging);
    free(dir);
    if (!c->f) { free(c); return NULL; }
    return c;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (!c) return;
    osom_fmu_free(F(c));
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stop_defined, fmi2Real t_stop)
{
    (void)stop_defined; (void)t_stop;
    return c ? RC(osom_fmu_setup(F(c), tol_defined, tol, t0)) : fmi2Error;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return c ? RC(osom_fmu_enter_init(F(c))) : fmi2Error; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return c ? RC(osom_fmu_exit_init(F(c))) : fmi2Error; }
fmi2Status fmi2Terminate(fmi2Component c) { return c ? RC(osom_fmu_terminate(F(c))) : fmi2Error; }
fmi2Status fmi2Reset(fmi2Component c) { return c ? RC(osom_fmu_reset(F(c))) : fmi2Error; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    return c ? RC(osom_fmu_get(F(c), vr, nvr, value)) : fmi2Error;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    return c ? RC(osom_fmu_set(F(c), vr, nvr, value)) : fmi2Error;
}

/* the FMU has Real variables and one String (vtf) */
static fmi2Status none(fmi2Component c, size_t nvr, const char *fn)
{
    if (!c) return fmi2Error;
    return nvr ? RC(osom_fmu_error(F(c), "%s: this FMU has Real and String variables only", fn)) : fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer v[])
{ (void)vr; (void)v; return none(c, nvr, "fmi2GetInteger"); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean v[])
{ (void)vr; (void)v; return none(c, nvr, "fmi2GetBoolean"); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String v[])
{ return c ? RC(osom_fmu_get_string(F(c), vr, nvr, v)) : fmi2Error; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer v[])
{ (void)vr; (void)v; return none(c, nvr, "fmi2SetInteger"); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean v[])
{ (void)vr; (void)v; return none(c, nvr, "fmi2SetBoolean"); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String v[])
{ return c ? RC(osom_fmu_set_string(F(c), vr, nvr, v)) : fmi2Error; }

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior)
{
    (void)no_prior;
    return c ? RC(osom_fmu_step(F(c), t, h)) : fmi2Error;
}

/* what the model description declares the FMU does not do */
static fmi2Status not_provided(fmi2Component c, const char *what)
{
    return c ? RC(osom_fmu_error(F(c), "%s", what)) : fmi2Error;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    return not_provided(c, "fmi2CancelStep: the FMU steps synchronously (canRunAsynchronuously is false)");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr; (void)order; (void)value;
    return nvr ? not_provided(c, "fmi2SetRealInputDerivatives: the inputs are held over a step "
                                 "(canInterpolateInputs is false)") : fmi2OK;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr; (void)order; (void)value;
    return nvr ? not_provided(c, "fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder 0)") : fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)du; (void)dz;
    return not_provided(c, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative is false)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v)
{
    (void)s; (void)v;
    return not_provided(c, "fmi2GetStatus: the FMU steps synchronously and has no status to ask for");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v)
{
    if (c && v && s == fmi2LastSuccessfulTime && osom_fmu_time(F(c), v) == 0) return fmi2OK;
    return not_provided(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime, once the model is built");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v)
{ (void)s; (void)v; return not_provided(c, "fmi2GetIntegerStatus: no such status"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v)
{ (void)s; (void)v; return not_provided(c, "fmi2GetBooleanStatus: no such status"); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v)
{ (void)s; (void)v; return not_provided(c, "fmi2GetStringStatus: no such status"); }

/* ---- FMU state --------------------------------------------------------- */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *st)
{
    return c ? RC(osom_fmu_state_get(F(c), st)) : fmi2Error;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate st)
{
    return c ? RC(osom_fmu_state_set(F(c), st)) : fmi2Error;
}

/* a freed or foreign state is an error (logged when c is given), not a double free */
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *st)
{
    if (!st || !*st) return fmi2OK;
    if (osom_fmu_state_free(c ? F(c) : NULL, *st)) return fmi2Error;
    *st = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate st, size_t *size)
{
    return c ? RC(osom_fmu_state_size(F(c), st, size)) : fmi2Error;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate st, fmi2Byte out[], size_t size)
{
    return c ? RC(osom_fmu_state_serialize(F(c), st, out, size)) : fmi2Error;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte in[], size_t size, fmi2FMUstate *st)
{
    return c ? RC(osom_fmu_state_deserialize(F(c), in, size, st)) : fmi2Error;
}
