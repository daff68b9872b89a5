/* fmi3.c - osom as an FMI 3.0 co-simulation FMU: the fmi3* API over one
 * instance (instance.c), the same as fmi2.c's; Float64 variables and the
 * String vtf, the time as the independent variable, no event mode, FMU state;
 * the functions of model exchange and scheduled execution refuse.           */
#include <stdlib.h>

#include <fmi3Functions.h>     /* third_party/fmi3, the standard's headers */
#include "instance.h"

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback  log;
    osom_fmu *f;
} fmi3_inst;

static void log_fmi3(void *env, const char *instance, int error, const char *cat, const char *msg)
{
    (void)instance;
    const fmi3_inst *c = env;
    if (c->log) c->log(c->env, error ? fmi3Error : fmi3OK, cat, msg);
}

#define F(c) (((fmi3_inst *)(c))->f)
#define RC(x) ((x) ? fmi3Error : fmi3OK)

static fmi3Status refuse(fmi3Instance c, const char *what)
{
    return c ? RC(osom_fmu_error(F(c), "%s", what)) : fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[])
{
    (void)n; (void)cats;
    if (!c) return fmi3Error;
    osom_fmu_set_logging(F(c), on);
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t nrequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update)
{
    (void)visible; (void)early_return; (void)required; (void)nrequired; (void)update;
    fmi3_inst *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->env = env;
    c->log = log;
    if (event_mode) {
        log_fmi3(c, name, 1, "logStatusError", "this FMU has no event mode (hasEventMode is false)");
        free(c);
        return NULL;
    }
    if (!resources || !*resources) {
        log_fmi3(c, name, 1, "logStatusError", "no resource location given (resourcePath is NULL or empty): the FMU "
                 "reads its case from its resources folder");
        free(c);
        return NULL;
    }
    c->f = osom_fmu_new(name, resources, token, log_fmi3, c, logging);
    if (!c->f) { free(c); return NULL; }
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log)
{
    (void)token; (void)resources; (void)visible; (void)logging;
    if (log) log(env, fmi3Error, "logStatusError", "this FMU is for co-simulation only (no model exchange)");
    (void)name;
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock)
{
    (void)name; (void)token; (void)resources; (void)visible; (void)logging; (void)clock; (void)lock; (void)unlock;
    if (log) log(env, fmi3Error, "logStatusError", "this FMU is for co-simulation only (no scheduled execution)");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c)
{
    if (!c) return;
    osom_fmu_free(F(c));
    free(c);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_defined, fmi3Float64 tol, fmi3Float64 t0,
                                       fmi3Boolean stop_defined, fmi3Float64 t_stop)
{
    (void)stop_defined; (void)t_stop;
    if (!c) return fmi3Error;
    if (osom_fmu_setup(F(c), tol_defined, tol, t0)) return fmi3Error;
    return RC(osom_fmu_enter_init(F(c)));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { return c ? RC(osom_fmu_exit_init(F(c))) : fmi3Error; }
fmi3Status fmi3Terminate(fmi3Instance c) { return c ? RC(osom_fmu_terminate(F(c))) : fmi3Error; }
fmi3Status fmi3Reset(fmi3Instance c) { return c ? RC(osom_fmu_reset(F(c))) : fmi3Error; }
fmi3Status fmi3EnterEventMode(fmi3Instance c) { return refuse(c, "fmi3EnterEventMode: no event mode"); }
fmi3Status fmi3EnterStepMode(fmi3Instance c) { return refuse(c, "fmi3EnterStepMode: no event mode"); }

/* ---- values: Float64 and String scalars (nValues = nValueReferences) --- */

#define SCALARS(Fn, CT, CONST, call)                                                                             \
    fmi3Status fmi3##Fn(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CONST CT v[], size_t nv)      \
    {                                                                                                            \
        if (!c) return fmi3Error;                                                                                \
        if (nv != nvr) return refuse(c, "fmi3" #Fn ": every variable is a scalar (nValues = nValueReferences)"); \
        return RC(call(F(c), vr, nvr, v));                                                                       \
    }
SCALARS(GetFloat64, fmi3Float64, , osom_fmu_get)
SCALARS(SetFloat64, fmi3Float64, const, osom_fmu_set)
SCALARS(GetString, fmi3String, , osom_fmu_get_string)
SCALARS(SetString, fmi3String, const, osom_fmu_set_string)

/* the other types: there are none */
#define NO_TYPE(T, CT)                                                                                           \
    fmi3Status fmi3Get##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CT v[], size_t nv)          \
    {                                                                                                            \
        (void)vr; (void)v; (void)nv;                                                                             \
        return nvr ? refuse(c, "fmi3Get" #T ": this FMU has Float64 and String variables only") : fmi3OK;        \
    }                                                                                                            \
    fmi3Status fmi3Set##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CT v[], size_t nv)    \
    {                                                                                                            \
        (void)vr; (void)v; (void)nv;                                                                             \
        return nvr ? refuse(c, "fmi3Set" #T ": this FMU has Float64 and String variables only") : fmi3OK;        \
    }
NO_TYPE(Float32, fmi3Float32)
NO_TYPE(Int8, fmi3Int8)
NO_TYPE(UInt8, fmi3UInt8)
NO_TYPE(Int16, fmi3Int16)
NO_TYPE(UInt16, fmi3UInt16)
NO_TYPE(Int32, fmi3Int32)
NO_TYPE(UInt32, fmi3UInt32)
NO_TYPE(Int64, fmi3Int64)
NO_TYPE(UInt64, fmi3UInt64)
NO_TYPE(Boolean, fmi3Boolean)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[], fmi3Binary v[],
                         size_t nv)
{ (void)vr; (void)sizes; (void)v; (void)nv; return nvr ? refuse(c, "fmi3GetBinary: no Binary variables") : fmi3OK; }
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv)
{ (void)vr; (void)sizes; (void)v; (void)nv; return nvr ? refuse(c, "fmi3SetBinary: no Binary variables") : fmi3OK; }
fmi3Status fmi3GetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock v[])
{ (void)vr; (void)v; return nvr ? refuse(c, "fmi3GetClock: no clocks") : fmi3OK; }
fmi3Status fmi3SetClock(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock v[])
{ (void)vr; (void)v; return nvr ? refuse(c, "fmi3SetClock: no clocks") : fmi3OK; }

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr, size_t *n)
{ (void)vr; (void)n; return refuse(c, "fmi3GetNumberOfVariableDependencies: not provided"); }
fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dep, size_t ei_dep[], fmi3ValueReference ind[],
                                       size_t ei_ind[], fmi3DependencyKind kinds[], size_t n)
{ (void)dep; (void)ei_dep; (void)ind; (void)ei_ind; (void)kinds; (void)n;
  return refuse(c, "fmi3GetVariableDependencies: not provided"); }

/* ---- FMU state --------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *st)
{ return c ? RC(osom_fmu_state_get(F(c), st)) : fmi3Error; }
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState st)
{ return c ? RC(osom_fmu_state_set(F(c), st)) : fmi3Error; }
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *st)      /* as fmi2FreeFMUstate */
{
    if (!st || !*st) return fmi3OK;
    if (osom_fmu_state_free(c ? F(c) : NULL, *st)) return fmi3Error;
    *st = NULL;
    return fmi3OK;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState st, size_t *size)
{ return c ? RC(osom_fmu_state_size(F(c), st, size)) : fmi3Error; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState st, fmi3Byte out[], size_t size)
{ return c ? RC(osom_fmu_state_serialize(F(c), st, out, size)) : fmi3Error; }
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte in[], size_t size, fmi3FMUState *st)
{ return c ? RC(osom_fmu_state_deserialize(F(c), in, size, st)) : fmi3Error; }

/* ---- derivatives, configuration, clocks, discrete states: not provided -- */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                        const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                        fmi3Float64 sens[], size_t nsens)
{ (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
  return refuse(c, "fmi3GetDirectionalDerivative: not provided (providesDirectionalDerivatives is false)"); }
fmi3Status fmi3GetAdjointDerivative(fmi3Instance c, const fmi3ValueReference u[], size_t nu,
                                    const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[], size_t ns,
                                    fmi3Float64 sens[], size_t nsens)
{ (void)u; (void)nu; (void)k; (void)nk; (void)seed; (void)ns; (void)sens; (void)nsens;
  return refuse(c, "fmi3GetAdjointDerivative: not provided (providesAdjointDerivatives is false)"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c)
{ return refuse(c, "fmi3EnterConfigurationMode: no structural parameters"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c)
{ return refuse(c, "fmi3ExitConfigurationMode: no structural parameters"); }
fmi3Status fmi3GetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 iv[],
                                  fmi3IntervalQualifier q[])
{ (void)vr; (void)n; (void)iv; (void)q; return refuse(c, "fmi3GetIntervalDecimal: no clocks"); }
fmi3Status fmi3GetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[],
                                   fmi3UInt64 res[], fmi3IntervalQualifier q[])
{ (void)vr; (void)n; (void)cnt; (void)res; (void)q; return refuse(c, "fmi3GetIntervalFraction: no clocks"); }
fmi3Status fmi3GetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[])
{ (void)vr; (void)n; (void)s; return refuse(c, "fmi3GetShiftDecimal: no clocks"); }
fmi3Status fmi3GetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[],
                                fmi3UInt64 res[])
{ (void)vr; (void)n; (void)cnt; (void)res; return refuse(c, "fmi3GetShiftFraction: no clocks"); }
fmi3Status fmi3SetIntervalDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 iv[])
{ (void)vr; (void)n; (void)iv; return refuse(c, "fmi3SetIntervalDecimal: no clocks"); }
fmi3Status fmi3SetIntervalFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 cnt[],
                                   const fmi3UInt64 res[])
{ (void)vr; (void)n; (void)cnt; (void)res; return refuse(c, "fmi3SetIntervalFraction: no clocks"); }
fmi3Status fmi3SetShiftDecimal(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[])
{ (void)vr; (void)n; (void)s; return refuse(c, "fmi3SetShiftDecimal: no clocks"); }
fmi3Status fmi3SetShiftFraction(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 cnt[],
                                const fmi3UInt64 res[])
{ (void)vr; (void)n; (void)cnt; (void)res; return refuse(c, "fmi3SetShiftFraction: no clocks"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c)
{ return refuse(c, "fmi3EvaluateDiscreteStates: no event mode"); }
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *need, fmi3Boolean *term, fmi3Boolean *nom,
                                    fmi3Boolean *vals, fmi3Boolean *next_defined, fmi3Float64 *next)
{ (void)need; (void)term; (void)nom; (void)vals; (void)next_defined; (void)next;
  return refuse(c, "fmi3UpdateDiscreteStates: no event mode"); }

/* model exchange */
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return refuse(c, "no model exchange"); }
fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_prior, fmi3Boolean *event, fmi3Boolean *term)
{ (void)no_prior; (void)event; (void)term; return refuse(c, "no model exchange"); }
fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 t) { (void)t; return refuse(c, "no model exchange"); }
fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n)
{ (void)x; (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n)
{ (void)dx; (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 ev[], size_t n)
{ (void)ev; (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n)
{ (void)x; (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n)
{ (void)x; (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) { (void)n; return refuse(c, "no model exchange"); }
fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) { (void)n; return refuse(c, "no model exchange"); }

/* ---- co-simulation ----------------------------------------------------- */

fmi3Status fmi3GetOutputDerivatives(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 ord[],
                                    fmi3Float64 v[], size_t nv)
{ (void)vr; (void)ord; (void)v; (void)nv;
  return nvr ? refuse(c, "fmi3GetOutputDerivatives: not provided (maxOutputDerivativeOrder 0)") : fmi3OK; }

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event,
                      fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last)
{
    (void)no_prior;
    if (!c) return fmi3Error;
    if (event) *event = fmi3False;
    if (terminate) *terminate = fmi3False;
    if (early) *early = fmi3False;
    int rc = osom_fmu_step(F(c), t, h);
    if (last) osom_fmu_time(F(c), last);
    return RC(rc);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance c, fmi3ValueReference clock, fmi3Float64 t)
{ (void)clock; (void)t; return refuse(c, "no scheduled execution"); }
