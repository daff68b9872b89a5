/* layout.c - finalising a model (osom_model_finalize): the components' checks
 * and links, the state vector's layout, the names and units of states and
 * signals (OSOM_UNIT_LINK resolved) and inputs, the output levels, the bodies, the breakpoints, and the
 * Jacobian's structure (pattern.c). */
/* The state vector: for every non-tank node its pressure p, compression
 * volume v_comp and compression energy e_comp, then every component's own
 * states in the order they were added.                                      */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "sim_internal.h"

/* a node's pressure is a state; its compressed volume and energy are
 * bookkeeping quadratures (core/rhs.c's node equation) */
const osom_var_spec osom_node_states[3] = {
    {"p", "Pa", 1e5, "node pressure, absolute (the state of the node equation)"},
    {"v_comp", "m^3", 1e-3, "integral of (volume / beta) dp/dt: oil volume taken up by compressing the oil at the node", 1},
    {"e_comp", "J", 1e3, "integral of (p - p_tank) (volume / beta) dp/dt: energy stored by compressing the oil at the node", 1},
};
const osom_var_spec osom_node_signals[2] = {
    {"beta", "Pa", 1e5, "effective bulk modulus of the oil at the node's pressure (the fluid law; accumulators' capacitance not included)"},
    {"volume", "m^3", 1e-3, "node volume: its own plus the volumes its components' ports add (cylinder chambers, pipe halves)"},
};

static char *join(const char *a, const char *b)
{
    size_t n = strlen(a) + strlen(b) + 2;
    char *s = malloc(n);
    if (s) snprintf(s, n, "%s.%s", a, b);
    return s;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* unit of component C's table with OSOM_UNIT_LINK replaced by the unit of the
 * output its first link reads (comp.h); a new string kept in m->unit_own, or
 * unit itself when it has no placeholder or C no link.  NULL: out of memory. */
static const char *link_unit(osom_model *m, const osom_comp *C, const char *unit)
{
    const char *at = strstr(unit, OSOM_UNIT_LINK);
    if (!at || C->nlinks < 1) return unit;
    const char *lu = m->comp[C->links[0]].type->outs[C->link_out[0]].unit;
    size_t np = strlen(OSOM_UNIT_LINK), n = strlen(unit) - np + strlen(lu) + 1;
    char *u = malloc(n);
    if (!u) return NULL;
    snprintf(u, n, "%.*s%s%s", (int)(at - unit), unit, lu, at + np);
    m->unit_own[m->nunit_own++] = u;
    return u;
}

static int out_index(const osom_comp_type *T, const char *name)
{
    for (int k = 0; k < T->nout; k++)
        if (!strcmp(T->outs[k].name, name)) return k;
    return -1;
}

int osom_model_finalize(osom_model *m, char *err)
{
    if (m->finalized) return 0;
    if (m->fluid.variable_beta && m->fluid.beta_f <= 0) return osom_model_fail(err, "fluid.beta_f must be > 0%s%s", "", "");
    /* component checks */
    for (int c = 0; c < m->ncomp; c++) {
        osom_comp *C = &m->comp[c];
        if (C->type->check) {
            char msg[OSOM_ERRLEN - 128];
            if (C->type->check(C->p, msg, sizeof msg)) {
                if (err) snprintf(err, OSOM_ERRLEN, "%s '%s': %s", C->type->name, C->name, msg);
                return -1;
            }
        }
        for (int j = 0; j < C->nlinks; j++) {
            if (C->links[j] >= m->ncomp || C->links[j] == c) {
                if (err) snprintf(err, OSOM_ERRLEN, "%s '%s': link %d names component %d, which %s",
                                  C->type->name, C->name, j, C->links[j],
                                  C->links[j] == c ? "is itself" : "does not exist");
                return -1;
            }
            const osom_comp *L = &m->comp[C->links[j]];
            int k = out_index(L->type, C->type->link_out);
            int width = osom_link_width(C->type);
            if (k >= 0 && k + width > L->type->nout) k = -1;
            if (k < 0) {
                if (err) snprintf(err, OSOM_ERRLEN, "%s '%s' links to %s '%s', which has no output '%s'",
                                  C->type->name, C->name, L->type->name, L->name, C->type->link_out);
                return -1;
            }
            C->link_out[j] = k;
        }
    }
    /* counts and offsets */
    int ns = 0, nsig = 0, nout = 0, nin = 0, nu = 0;
    for (int i = 0; i < m->nnode; i++) {
        osom_node *nd = &m->node[i];
        if (nd->tank) { nd->state = -1; continue; }
        nd->state = ns; ns += 3;
        nd->sig = nsig; nsig += 2;
    }
    for (int c = 0; c < m->ncomp; c++) {
        osom_comp *C = &m->comp[c];
        C->nx = C->type->nstates ? C->type->nstates(C->p) : C->type->nx;
        C->nbody = !C->type->poses ? 0 : C->type->nbodies ? C->type->nbodies(C->p) : C->type->nbody_max;
        C->bodyoff = m->nbody; m->nbody += C->nbody;
        C->xoff = ns; ns += C->nx;
        C->sigoff = nsig; nsig += C->type->nsig;
        C->outoff = nout; nout += C->type->nout;
        C->inoff = nin; nin += C->nlinks * osom_link_width(C->type);
        C->uoff = nu; nu += C->type->nu;
        C->workoff = m->nwork;
        m->nwork += C->type->nwork ? C->type->nwork(C->p) : 0;
    }
    m->nstate = ns; m->nsignal = nsig; m->nout = nout; m->nin = nin; m->ninput = nu;
    m->in_src = malloc(((size_t)nin + 1) * sizeof(int));
    if (!m->in_src) return osom_model_fail(err, "out of memory%s%s", "", "");
    for (int c = 0; c < m->ncomp; c++) {
        const osom_comp *C = &m->comp[c];
        int width = osom_link_width(C->type);
        for (int j = 0; j < C->nlinks; j++)
            for (int w = 0; w < width; w++)
                m->in_src[C->inoff + j * width + w] = m->comp[C->links[j]].outoff + C->link_out[j] + w;
    }
    if (ns == 0)
        return osom_model_fail(err, "the network has no state to integrate: every node is a tank and no "
                    "component has a state%s%s", "", "");
    m->state_name = calloc((size_t)ns + 1, sizeof(char *));
    m->state_unit = calloc((size_t)ns + 1, sizeof(char *));
    m->state_scale = calloc((size_t)ns + 1, sizeof(double));
    m->y0 = calloc((size_t)ns + 1, sizeof(double));
    m->state_quad = calloc((size_t)ns + 1, sizeof(int));
    m->dyn_idx = calloc((size_t)ns + 1, sizeof(int));
    m->quad_idx = calloc((size_t)ns + 1, sizeof(int));
    m->state_slow = calloc((size_t)ns + 1, sizeof(int));
    m->signal_name = calloc((size_t)nsig + 1, sizeof(char *));
    m->signal_unit = calloc((size_t)nsig + 1, sizeof(char *));
    m->input_name = calloc((size_t)nu + 1, sizeof(char *));
    m->input_spec = calloc((size_t)nu + 1, sizeof(*m->input_spec));
    m->input_unit = calloc((size_t)nu + 1, sizeof(*m->input_unit));
    m->unit_own = calloc((size_t)ns + (size_t)nsig + (size_t)nu + 1, sizeof(char *));
    m->order = calloc((size_t)m->ncomp + 1, sizeof(int));
    if (!m->state_name || !m->state_unit || !m->state_scale || !m->y0 || !m->signal_name ||
        !m->state_quad || !m->dyn_idx || !m->quad_idx || !m->state_slow ||
        !m->signal_unit || !m->input_name || !m->input_spec || !m->input_unit || !m->unit_own || !m->order)
        return osom_model_fail(err, "out of memory%s%s", "", "");
    int nameok = 1;
    for (int i = 0; i < m->nnode; i++) {
        osom_node *nd = &m->node[i];
        if (nd->tank) continue;
        for (int k = 0; k < 3; k++) {
            m->state_name[nd->state + k] = join(nd->name, osom_node_states[k].name);
            m->state_unit[nd->state + k] = osom_node_states[k].unit;
            m->state_scale[nd->state + k] = osom_node_states[k].scale;
            m->state_quad[nd->state + k] = osom_node_states[k].quad;
        }
        m->y0[nd->state] = nd->p0;
        m->y0[nd->state + 1] = 0.0;
        m->y0[nd->state + 2] = 0.0;
        for (int k = 0; k < 2; k++) {
            m->signal_name[nd->sig + k] = join(nd->name, osom_node_signals[k].name);
            m->signal_unit[nd->sig + k] = osom_node_signals[k].unit;
        }
        nameok &= m->state_name[nd->state] && m->state_name[nd->state + 1] &&
                  m->state_name[nd->state + 2] && m->signal_name[nd->sig] && m->signal_name[nd->sig + 1];
    }
    for (int c = 0; c < m->ncomp; c++) {
        osom_comp *C = &m->comp[c];
        const osom_comp_type *T = C->type;
        double *x0 = m->y0 + C->xoff;
        if (T->init) T->init(C->p, x0);
        for (int k = C->nx; k < T->nx; k++)
            if (C->x0_set[k])
                return osom_model_fail(err, "component '%s' has no state '%s' with these parameters", C->name,
                            T->states[k].name);
        for (int k = 0; k < C->nx; k++)
            if (C->x0_set[k]) x0[k] = C->x0[k];
        if (T->settle || T->check_sea || T->check_hydro) {
            char msg[OSOM_ERRLEN - 128];
            if ((T->settle && T->settle(C->p, x0, C->x0_set, msg, sizeof msg)) ||
                (T->check_sea && T->check_sea(C->p, x0, m->sea, msg, sizeof msg)) ||
                (T->check_hydro && T->check_hydro(C->p, m->hydro, msg, sizeof msg))) {
                if (err) snprintf(err, OSOM_ERRLEN, "%s '%s': %s", T->name, C->name, msg);
                return -1;
            }
        }
        for (int k = 0; k < C->nx; k++) {
            m->state_name[C->xoff + k] = join(C->name, T->states[k].name);
            m->state_unit[C->xoff + k] = link_unit(m, C, T->states[k].unit);
            m->state_scale[C->xoff + k] = T->state_scale ? T->state_scale(C->p, m->hydro, k) : T->states[k].scale;
            m->state_quad[C->xoff + k] = T->states[k].quad ? 1 : 0;
            m->state_slow[C->xoff + k] = T->states[k].slow && !T->states[k].quad;
            nameok &= m->state_name[C->xoff + k] != NULL && m->state_unit[C->xoff + k] != NULL;
        }
        for (int k = 0; k < T->nsig; k++) {
            m->signal_name[C->sigoff + k] = join(C->name, T->signals[k].name);
            m->signal_unit[C->sigoff + k] = link_unit(m, C, T->signals[k].unit);
            nameok &= m->signal_name[C->sigoff + k] != NULL && m->signal_unit[C->sigoff + k] != NULL;
        }
        for (int k = 0; k < T->nu; k++) {
            m->input_name[C->uoff + k] = join(C->name, T->inputs[k].name);
            m->input_spec[C->uoff + k] = &T->inputs[k];
            m->input_unit[C->uoff + k] = link_unit(m, C, T->inputs[k].unit);
            nameok &= m->input_name[C->uoff + k] != NULL && m->input_unit[C->uoff + k] != NULL;
        }
    }
    m->body_name = calloc((size_t)m->nbody + 1, sizeof(char *));
    if (!m->body_name) return osom_model_fail(err, "out of memory%s%s", "", "");
    for (int c = 0; c < m->ncomp; c++) {
        osom_comp *C = &m->comp[c];
        for (int k = 0; k < C->nbody; k++) {
            m->body_name[C->bodyoff + k] = join(C->name, C->type->bodies[k]);
            nameok &= m->body_name[C->bodyoff + k] != NULL;
        }
    }
    if (!nameok) return osom_model_fail(err, "out of memory%s%s", "", "");
    /* dynamic states go to the implicit solver, quadratures beside it */
    m->ndyn = m->nquad = 0;
    for (int i = 0; i < ns; i++) {
        if (m->state_quad[i]) m->quad_idx[m->nquad++] = i;
        else m->dyn_idx[m->ndyn++] = i;
    }
    if (m->ndyn == 0) {              /* nothing but integrals: treat all as dynamic */
        for (int i = 0; i < ns; i++) { m->state_quad[i] = 0; m->dyn_idx[i] = i; }
        m->ndyn = ns; m->nquad = 0;
    }
    for (int c = 0; c < m->ncomp; c++) {
        osom_comp *C = &m->comp[c];
        C->quad_free = C->type->nports == 0;
        for (int k = 0; k < C->nx; k++)
            if (m->state_quad[C->xoff + k]) C->quad_free = 0;
    }
    m->dyn_pos = malloc(((size_t)ns + 1) * sizeof(int));
    if (!m->dyn_pos) return osom_model_fail(err, "out of memory%s%s", "", "");
    for (int i = 0; i < ns; i++) m->dyn_pos[i] = -1;
    for (int i = 0; i < m->ndyn; i++) m->dyn_pos[m->dyn_idx[i]] = i;
    if (osom_jac_pattern(m) || osom_jac_layout(m)) return osom_model_fail(err, "out of memory%s%s", "", "");
    /* outputs are evaluated level by level */
    int k = 0;
    for (int lev = 0; lev <= 4; lev++)
        for (int c = 0; c < m->ncomp; c++)
            if (m->comp[c].type->level == lev) m->order[k++] = c;
    if (k != m->ncomp) return osom_model_fail(err, "component level out of range%s%s", "", "");
    /* sorted unique breakpoints (times where inputs jump) */
    int nb = 0;
    double tmp[OSOM_MAX_BREAKS];
    for (int c = 0; c < m->ncomp; c++)
        if (m->comp[c].type->breaks) nb += m->comp[c].type->breaks(m->comp[c].p, tmp, OSOM_MAX_BREAKS);
    m->breaks = calloc((size_t)nb + 1, sizeof(double));
    if (!m->breaks) return osom_model_fail(err, "out of memory%s%s", "", "");
    nb = 0;
    for (int c = 0; c < m->ncomp; c++)
        if (m->comp[c].type->breaks) nb += m->comp[c].type->breaks(m->comp[c].p, m->breaks + nb, OSOM_MAX_BREAKS);
    qsort(m->breaks, (size_t)nb, sizeof(double), cmp_double);
    int u = 0;
    for (int i = 0; i < nb; i++)
        if (u == 0 || m->breaks[i] > m->breaks[u - 1]) m->breaks[u++] = m->breaks[i];
    m->nbreak = u;
    /* the range-limited states */
    int nl = 0;
    for (int c = 0; c < m->ncomp; c++) nl += m->comp[c].type->nlimit;
    m->lim_state = malloc(((size_t)nl + 1) * sizeof(int));
    m->lim_comp = malloc(((size_t)nl + 1) * sizeof(int));
    m->lim_par = malloc(((size_t)nl + 1) * sizeof(int));
    m->lim_dyn = malloc(((size_t)nl + 1) * sizeof(int));
    m->lim_bound = malloc(((size_t)nl + 1) * sizeof(double));
    if (!m->lim_state || !m->lim_comp || !m->lim_par || !m->lim_dyn || !m->lim_bound)
        return osom_model_fail(err, "out of memory%s%s", "", "");
    m->nlim = 0;
    for (int c = 0; c < m->ncomp; c++)
        for (int i = 0; i < m->comp[c].type->nlimit; i++) {
            const int *l = m->comp[c].type->limits[i];
            if (l[0] >= m->comp[c].nx || m->dyn_pos[m->comp[c].xoff + l[0]] < 0) continue;   /* not used, or a quadrature */
            m->lim_state[m->nlim] = m->comp[c].xoff + l[0];
            m->lim_dyn[m->nlim] = m->dyn_pos[m->comp[c].xoff + l[0]];
            m->lim_comp[m->nlim] = c;
            m->lim_bound[m->nlim] = m->comp[c].p[l[1]];
            m->lim_par[m->nlim++] = l[1];
        }
    m->finalized = 1;
    return 0;
}
