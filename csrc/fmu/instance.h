/* instance.h - one FMU instance whatever the FMI version (instance.c): the
 * case read from the FMU's resources, its values by reference, the steps, the
 * FMU state; fmi2.c and fmi3.c are the two APIs over it.                    */
#ifndef OSOM_FMU_INSTANCE_H
#define OSOM_FMU_INSTANCE_H

#include <stddef.h>

/* The value references (osom.fmu writes modelDescription.xml by the same rule):
 * [0, nvalue) the description's numbers (osom_desc_values: parameters), then
 * the ninput inputs, the nstate states, the nsignal signals, the time (FMI
 * 3.0's independent variable, read only), the String vtf (the file to stream
 * the 3D scene to, "" for none) and the Real vtf_fps (its frames per second).*/

typedef struct osom_fmu osom_fmu;

/* the host's logger: error 1 for an error, 0 for information */
typedef void (*osom_fmu_log_fn)(void *env, const char *instance, int error, const char *category, const char *msg);

/* Read resource_dir/case.osom; NULL (the reason logged) when it cannot be read
 * or was exported with another token (the GUID of modelDescription.xml).    */
osom_fmu *osom_fmu_new(const char *name, const char *resource_dir, const char *token, osom_fmu_log_fn log,
                       void *env, int logging);
void osom_fmu_free(osom_fmu *f);
void osom_fmu_set_logging(osom_fmu *f, int on);
/* log an error of the API layer ("%s" in fmt takes a); returns -1 */
int osom_fmu_error(osom_fmu *f, const char *fmt, const char *a);

/* Every int function returns 0, or -1 with the error logged.                */
/* start time and tolerance (tol_defined 0: the case's rtol); before init    */
int osom_fmu_setup(osom_fmu *f, int tol_defined, double tol, double t0);
int osom_fmu_enter_init(osom_fmu *f);
int osom_fmu_exit_init(osom_fmu *f);        /* builds the model: parameters are fixed from here */
int osom_fmu_terminate(osom_fmu *f);        /* closes the VTF file, every frame committed */
int osom_fmu_reset(osom_fmu *f);            /* back to after instantiation, the exported values */

int osom_fmu_get(osom_fmu *f, const unsigned *vr, size_t n, double *v);
int osom_fmu_set(osom_fmu *f, const unsigned *vr, size_t n, const double *v);
/* the String variable (vtf); a got string lives until it is set again */
int osom_fmu_get_string(osom_fmu *f, const unsigned *vr, size_t n, const char **v);
int osom_fmu_set_string(osom_fmu *f, const unsigned *vr, size_t n, const char *const *v);

/* advance from t (the instance's time) by h > 0, inputs held; after a
 * failure the instance stays at its last completed step (time()) and refuses
 * further steps until a state is restored or it is reset                    */
int osom_fmu_step(osom_fmu *f, double t, double h);
/* the instance's time; -1 when the model is not built */
int osom_fmu_time(const osom_fmu *f, double *t);

/* FMU state: (t, states, inputs); restoring restarts the integrator there.
 * get fills *st (allocating it when NULL).                                  */
int osom_fmu_state_get(osom_fmu *f, void **st);
int osom_fmu_state_set(osom_fmu *f, const void *st);
/* a state pointer the host gives that is not live (freed, of another FMU, not
 * initialised) is an error, never read; an instance's states go with it     */
int osom_fmu_state_free(osom_fmu *f, void *st);
int osom_fmu_state_size(osom_fmu *f, const void *st, size_t *size);
int osom_fmu_state_serialize(osom_fmu *f, const void *st, void *out, size_t size);
int osom_fmu_state_deserialize(osom_fmu *f, const void *in, size_t size, void **st);

#endif
