/* friction.c - Coulomb, viscous, Stribeck and LuGre friction (thesis 5.1.10).
 *
 * sign(v) is replaced by tanh(v / v_eps) so the static models are smooth and
 * the stiff solver sees a finite Jacobian.  The LuGre model (Canudas de Wit
 * et al. 1995) carries its own bristle state z:
 *   g(v)  = fc + (fs - fc) exp(-(v/vs)^2)
 *   dz/dt = v - sigma0 |v| z / g(v)
 *   F     = sigma0 z + sigma1 dz/dt + b v
 */
#include <math.h>
#include <string.h>
#include "physics.h"

static double smooth_sign(double v, double eps) { return tanh(v / eps); }

static double viscous(const osom_friction_par *fp, double v)
{
    if (fp->delta == 1.0)
        return fp->b * v;
    return fp->b * pow(fabs(v), fp->delta) * smooth_sign(v, fp->v_eps);
}

double osom_friction(const osom_friction_par *fp, double v, double z, double *dz)
{
    *dz = 0.0;
    switch ((int)fp->model) {
    case OSOM_FRIC_COULOMB:                          /* eq. 5.18 */
        return fp->fc * smooth_sign(v, fp->v_eps);
    case OSOM_FRIC_VISCOUS:                          /* eq. 5.19 */
        return viscous(fp, v);
    case OSOM_FRIC_STRIBECK: {
        double r = v / fp->vs;
        double g = fp->fc + (fp->fs - fp->fc) * exp(-r * r);
        return g * smooth_sign(v, fp->v_eps) + viscous(fp, v);
    }
    case OSOM_FRIC_LUGRE: {
        double r = v / fp->vs;
        double g = fp->fc + (fp->fs - fp->fc) * exp(-r * r);
        if (g <= 0.0) {
            /* no dry friction: the bristles relax, only viscous remains */
            *dz = -z * fp->sigma0 / (fp->sigma1 > 0 ? fp->sigma1 : 1.0);
            return viscous(fp, v);
        }
        *dz = v - fp->sigma0 * fabs(v) * z / g;
        return fp->sigma0 * z + fp->sigma1 * (*dz) + viscous(fp, v);
    }
    default:
        return 0.0;
    }
}

double osom_friction_at(const double *block, double v, double z, double *dz)
{
    osom_friction_par fp;
    memcpy(&fp, block, sizeof fp);
    return osom_friction(&fp, v, z, dz);
}
