/* model.c - building a model (sim.h): the fluid, nodes, components with their
 * ports and links, parameters with their ranges, initial states and the sea;
 * the model's introspection (names, units, scales, bodies).  Finalising it
 * (checks and the state layout) is layout.c.                                */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "sim.h"
#include "base/physics.h"     /* OSOM_G */
#include "names.h"
#include "sim_internal.h"

#define NAMELEN 64

int osom_model_fail(char *err, const char *fmt, const char *a, const char *b)
{
    if (err) snprintf(err, OSOM_ERRLEN, fmt, a, b);
    return -1;
}

static void *grow(void *p, int n, size_t sz)
{
    /* grow to hold n elements, in steps of 16 */
    if (n % 16) return p;
    return realloc(p, (size_t)(n + 16) * sz);
}

osom_model *osom_model_new(void)
{
    osom_model *m = calloc(1, sizeof *m);
    if (!m) return NULL;
    m->fluid.rho = 870.0;
    m->fluid.nu = 4.6e-5;          /* ISO VG 46 at 40 C */
    m->fluid.p_tank = 1.0e5;
    m->fluid.variable_beta = 0;
    m->fluid.beta = 1.6e9;
    m->fluid.beta_f = 1.6e9;
    m->fluid.beta_wall = 200e9;
    m->fluid.air_ratio = 3e-4;
    m->fluid.p_min = 100.0;
    m->fluid.p_cav = 0.5e5;
    m->fluid.dp_lam = 1e3;
    return m;
}

static void free_names(char **v, int n)
{
    if (!v) return;
    for (int i = 0; i < n; i++) free(v[i]);
    free(v);
}

void osom_model_free(osom_model *m)
{
    if (!m) return;
    for (int c = 0; c < m->ncomp; c++) { free(m->comp[c].p); free(m->comp[c].x0); free(m->comp[c].x0_set); }
    free(m->comp);
    free(m->node);
    free_names(m->state_name, m->nstate);
    free_names(m->signal_name, m->nsignal);
    free_names(m->input_name, m->ninput);
    free(m->input_spec);
    free(m->input_unit);
    free_names(m->body_name, m->nbody);
    free_names(m->unit_own, m->nunit_own);
    free(m->state_unit); free(m->signal_unit); free(m->state_scale);
    free(m->state_quad); free(m->dyn_idx); free(m->quad_idx); free(m->state_slow);
    free(m->y0); free(m->order); free(m->breaks); free(m->in_src);
    free(m->jac_colptr); free(m->jac_rowind); free(m->jac_color_start); free(m->jac_color_cols);
    free(m->jac_rowptr); free(m->jac_rowcol); free(m->jac_rowk); free(m->dyn_pos);
    free(m->node_port_start); free(m->node_ports);
    free(m->lim_state); free(m->lim_dyn); free(m->lim_comp); free(m->lim_par); free(m->lim_bound);
    osom_sea_free(m->sea);
    osom_hydro_free(m->hydro);
    free(m);
}

static const struct { const char *key; size_t off; int is_int; double lo, hi; int lo_open; } fluid_keys[] = {
    {"rho", offsetof(osom_fluid, rho), 0, 1, 1e5, 0},   /* osom/model.py FLUID_SETTINGS says why */
    {"nu", offsetof(osom_fluid, nu), 0, 0, 1, 1},
    {"p_tank", offsetof(osom_fluid, p_tank), 0, 0, 1e9, 0},
    {"variable_beta", offsetof(osom_fluid, variable_beta), 1, 0, 1, 0},
    {"beta", offsetof(osom_fluid, beta), 0, 0, 1e13, 1},
    {"beta_f", offsetof(osom_fluid, beta_f), 0, 0, 1e13, 1},
    {"beta_wall", offsetof(osom_fluid, beta_wall), 0, 0, 1e15, 1},
    {"air_ratio", offsetof(osom_fluid, air_ratio), 0, 0, 1, 0},
    {"p_min", offsetof(osom_fluid, p_min), 0, 0, 1e9, 1},
    {"p_cav", offsetof(osom_fluid, p_cav), 0, 0, 1e9, 1},
    {"dp_lam", offsetof(osom_fluid, dp_lam), 0, 1e-9, 1e8, 0},   /* osom/model.py FLUID_SETTINGS says why */
};

static int range_msg(char *err, const char *what, double v, double lo, double hi, int lo_open, const char *unit)
{
    if (err)
        snprintf(err, OSOM_ERRLEN, "%s = %g is out of range: allowed %s%g, %g] %s", what, v,
                 lo_open ? "(" : "[", lo, hi, unit ? unit : "");
    return -1;
}

int osom_model_set_fluid(osom_model *m, const char *key, double v, char *err)
{
    char what[128];
    for (size_t i = 0; i < sizeof fluid_keys / sizeof fluid_keys[0]; i++) {
        if (strcmp(fluid_keys[i].key, key)) continue;
        snprintf(what, sizeof what, "fluid.%s", key);
        if (!isfinite(v) || v < fluid_keys[i].lo || v > fluid_keys[i].hi ||
            (fluid_keys[i].lo_open && v == fluid_keys[i].lo))
            return range_msg(err, what, v, fluid_keys[i].lo, fluid_keys[i].hi, fluid_keys[i].lo_open, "");
        char *base = (char *)&m->fluid + fluid_keys[i].off;
        if (fluid_keys[i].is_int) *(int *)base = (int)v;
        else *(double *)base = v;
        return 0;
    }
    return osom_model_fail(err, "unknown fluid property '%s'%s", key,
                " (rho, nu, p_tank, variable_beta, beta, beta_f, beta_wall, air_ratio, p_min, p_cav, dp_lam)");
}

static int find_node(const osom_model *m, const char *name)
{
    for (int i = 0; i < m->nnode; i++)
        if (!strcmp(m->node[i].name, name)) return i;
    return -1;
}

static int find_comp(const osom_model *m, const char *name)
{
    for (int i = 0; i < m->ncomp; i++)
        if (!strcmp(m->comp[i].name, name)) return i;
    return -1;
}

static int check_name(const char *name, char *err)
{
    size_t n = strlen(name);
    if (n == 0 || n >= NAMELEN) return osom_model_fail(err, "name '%s' must have 1 to 63 characters%s", name, "");
    for (size_t i = 0; i < n; i++) {
        char ch = name[i];
        if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_'))
            return osom_model_fail(err, "name '%s' may hold only letters, digits and '_'%s", name, "");
    }
    return 0;
}

int osom_model_add_node(osom_model *m, const char *name, int tank, double volume, double p0, char *err)
{
    char what[128];
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot add node '%s'%s", name, "");
    if (check_name(name, err)) return -1;
    if (find_node(m, name) >= 0 || find_comp(m, name) >= 0)
        return osom_model_fail(err, "name '%s' is used twice%s", name, "");
    snprintf(what, sizeof what, "%s.volume", name);   /* the dotted name with_params takes */
    if (!tank && (!isfinite(volume) || volume <= 0.0 || volume > 1e6))
        return range_msg(err, what, volume, 0, 1e6, 1, "m^3");
    snprintf(what, sizeof what, "%s.p0", name);
    if (!isfinite(p0) || p0 < 0.0 || p0 > 1e10)
        return range_msg(err, what, p0, 0, 1e10, 0, "Pa");
    m->node = grow(m->node, m->nnode, sizeof *m->node);
    if (!m->node) return osom_model_fail(err, "out of memory%s%s", "", "");
    osom_node *nd = &m->node[m->nnode];
    memset(nd, 0, sizeof *nd);
    snprintf(nd->name, sizeof nd->name, "%s", name);
    nd->tank = tank ? 1 : 0;
    nd->volume = tank ? 0.0 : volume;
    nd->p0 = p0;
    return m->nnode++;
}

int osom_model_add_comp(osom_model *m, const char *type, const char *name,
                        const int *ports, int nports, const int *links, int nlinks, char *err)
{
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot add component '%s'%s", name, "");
    const osom_comp_type *T = osom_comp_find(type);
    if (!T) {
        char known[400] = "";
        size_t len = 0;
        for (int i = 0; i < osom_n_comp_types; i++)
            len = osom_names_append(known, sizeof known, len, osom_comp_types[i]->name);
        return osom_model_fail(err, "unknown component type '%s' (known: %s)", type, known);
    }
    if (check_name(name, err)) return -1;
    if (find_node(m, name) >= 0 || find_comp(m, name) >= 0)
        return osom_model_fail(err, "name '%s' is used twice%s", name, "");
    if (nports != T->nports) {
        char b[96];
        snprintf(b, sizeof b, "%d ports but got %d", T->nports, nports);
        return osom_model_fail(err, "component '%s' needs %s", name, b);
    }
    for (int i = 0; i < nports; i++)
        if (ports[i] < 0 || ports[i] >= m->nnode) {
            char b[96];
            snprintf(b, sizeof b, "port %s: node index %d does not exist", T->ports[i], ports[i]);
            return osom_model_fail(err, "component '%s' %s", name, b);
        }
    if (nlinks < T->min_links || nlinks > T->max_links) {
        char b[96];
        snprintf(b, sizeof b, "%d to %d links but got %d", T->min_links, T->max_links, nlinks);
        return osom_model_fail(err, "component '%s' takes %s", name, b);
    }
    for (int i = 0; i < nlinks; i++)
        if (links[i] < 0) {       /* later components are allowed; checked at finalize */
            char b[96];
            snprintf(b, sizeof b, "link %d: component index %d does not exist", i, links[i]);
            return osom_model_fail(err, "component '%s' %s", name, b);
        }
    m->comp = grow(m->comp, m->ncomp, sizeof *m->comp);
    if (!m->comp) return osom_model_fail(err, "out of memory%s%s", "", "");
    osom_comp *c = &m->comp[m->ncomp];
    memset(c, 0, sizeof *c);
    c->type = T;
    snprintf(c->name, sizeof c->name, "%s", name);
    for (int i = 0; i < nports; i++) c->ports[i] = ports[i];
    c->nlinks = nlinks;
    for (int i = 0; i < nlinks; i++) c->links[i] = links[i];
    int np = osom_param_size(T);
    c->p = calloc((size_t)(np ? np : 1), sizeof(double));
    c->x0 = calloc((size_t)(T->nx ? T->nx : 1), sizeof(double));
    c->x0_set = calloc((size_t)(T->nx ? T->nx : 1), 1);
    if (!c->p || !c->x0 || !c->x0_set) {
        free(c->p); free(c->x0); free(c->x0_set);
        return osom_model_fail(err, "out of memory%s%s", "", "");
    }
    for (int i = 0; i < T->np; i++) {
        int off = osom_param_offset(T, i);
        if (T->params[i].len > 1) c->p[off] = 0.0;     /* empty array */
        else c->p[off] = T->params[i].def;
    }
    return m->ncomp++;
}

/* a parameter's unit for a message: OSOM_UNIT_LINK replaced by the unit of the
 * output the component's first link reads when that component is there
 * already, else explained (the link may name a component added later)     */
static const char *message_unit(const osom_model *m, const osom_comp *C, const char *unit, char *buf, size_t n)
{
    const char *at = strstr(unit, OSOM_UNIT_LINK);
    if (!at) return unit;
    const char *lu = NULL;
    if (C->nlinks > 0 && C->links[0] >= 0 && C->links[0] < m->ncomp && C->type->link_out) {
        const osom_comp_type *L = m->comp[C->links[0]].type;
        for (int k = 0; k < L->nout && !lu; k++)
            if (!strcmp(L->outs[k].name, C->type->link_out)) lu = L->outs[k].unit;
    }
    if (lu)
        snprintf(buf, n, "%.*s%s%s", (int)(at - unit), unit, lu, at + strlen(OSOM_UNIT_LINK));
    else
        snprintf(buf, n, "%s (%s: the unit of the linked component's '%s')", unit, OSOM_UNIT_LINK,
                 C->type->link_out ? C->type->link_out : "output");
    return buf;
}

/* the index of parameter pname of component ci, or -1 with the message (the known names) */
static int param_find(const osom_model *m, int ci, const char *pname, char *err)
{
    if (ci < 0 || ci >= m->ncomp) return osom_model_fail(err, "no component with that index (%s)%s", pname, "");
    const osom_comp *c = &m->comp[ci];
    const osom_comp_type *T = c->type;
    int i = osom_param_index(T, pname);
    if (i < 0) {
        /* as many names as fit (the crane vessel has more than the message holds),
         * then "..." */
        char known[768] = "";
        size_t len = 0;
        for (int k = 0; k < T->np; k++)
            len = osom_names_append(known, sizeof known, len, T->params[k].name);
        if (err) snprintf(err, OSOM_ERRLEN, "%s '%s' has no parameter '%s' (known: %s)", T->name, c->name, pname, known);
        return -1;
    }
    return i;
}

/* check the n values vals of parameter i of component c: count, finiteness, range */
static int param_check(const osom_model *m, const osom_comp *c, int i, const double *vals, int n, char *err)
{
    const osom_param_spec *ps = &c->type->params[i];
    const char *pname = ps->name;
    char what[192], ubuf[160];
    snprintf(what, sizeof what, "%s.%s", c->name, pname);
    const char *unit = message_unit(m, c, ps->unit, ubuf, sizeof ubuf);
    if (ps->len == 1 && n != 1) {
        if (err) snprintf(err, OSOM_ERRLEN, "%s takes one number, got %d", what, n);
        return -1;
    }
    if (ps->len > 1 && (n < 0 || n > ps->len)) {
        if (err) snprintf(err, OSOM_ERRLEN, "%s takes at most %d numbers, got %d", what, ps->len, n);
        return -1;
    }
    for (int k = 0; k < n; k++) {
        double v = vals[k];
        if (!isfinite(v) && !(isinf(v) && v > 0 && isinf(ps->hi))) {
            if (err) snprintf(err, OSOM_ERRLEN, "%s = %g is not a finite number: allowed %s%g, %g] %s",
                              what, v, ps->lo_open ? "(" : "[", ps->lo, ps->hi, unit);
            return -1;
        }
        if (v < ps->lo || v > ps->hi || (ps->lo_open && v == ps->lo))
            return range_msg(err, what, v, ps->lo, ps->hi, ps->lo_open, unit);
    }
    return 0;
}

int osom_model_set_param(osom_model *m, int ci, const char *pname, const double *vals, int n, char *err)
{
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot set '%s'%s", pname, "");
    int i = param_find(m, ci, pname, err);
    if (i < 0) return -1;
    osom_comp *c = &m->comp[ci];
    const osom_param_spec *ps = &c->type->params[i];
    if (param_check(m, c, i, vals, n, err)) return -1;
    int off = osom_param_offset(c->type, i);
    if (ps->len > 1) {
        c->p[off] = n;
        for (int k = 0; k < n; k++) c->p[off + 1 + k] = vals[k];
    } else {
        c->p[off] = vals[0];
    }
    return 0;
}

int osom_model_tune_param(osom_model *m, int ci, const char *pname, double v, char *err)
{
    if (!m->finalized) return osom_model_set_param(m, ci, pname, &v, 1, err);
    int i = param_find(m, ci, pname, err);
    if (i < 0) return -1;
    osom_comp *c = &m->comp[ci];
    const osom_comp_type *T = c->type;
    if (!T->params[i].tunable || T->params[i].len != 1) {
        if (err) snprintf(err, OSOM_ERRLEN, "parameter %s.%s is fixed: it is read when the model is built; set it "
                          "before initialisation ends (or rebuild the model)", c->name, pname);
        return -1;
    }
    if (param_check(m, c, i, &v, 1, err)) return -1;
    int off = osom_param_offset(T, i);
    double old = c->p[off];
    if (old == v) return 0;
    c->p[off] = v;
    if (T->check) {                      /* the type's cross-parameter checks, as at finalize */
        char msg[OSOM_ERRLEN - 128];
        if (T->check(c->p, msg, sizeof msg)) {
            c->p[off] = old;
            if (err) snprintf(err, OSOM_ERRLEN, "%s '%s': %s", T->name, c->name, msg);
            return -1;
        }
    }
    return 1;
}

int osom_model_set_init(osom_model *m, int ci, const char *sname, double v, char *err)
{
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot set initial '%s'%s", sname, "");
    if (ci < 0 || ci >= m->ncomp) return osom_model_fail(err, "no component with that index (%s)%s", sname, "");
    osom_comp *c = &m->comp[ci];
    if (!isfinite(v)) return osom_model_fail(err, "initial %s of '%s' is not finite", sname, c->name);
    for (int k = 0; k < c->type->nx; k++)
        if (!strcmp(c->type->states[k].name, sname)) {
            c->x0_set[k] = 1;
            c->x0[k] = v;
            return 0;
        }
    return osom_model_fail(err, "component '%s' has no state '%s'", c->name, sname);
}

int osom_model_set_sea(osom_model *m, int n, const double *omega, const double *amp,
                       const double *phase, const double *dir, double depth, char *err)
{
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot set the sea%s%s", "", "");
    if (m->hydro) return osom_model_fail(err, "set the sea before the hydrodynamic database (it binds to the sea)%s%s", "", "");
    osom_sea *sea = osom_sea_new(n, omega, amp, phase, dir, depth, OSOM_G, err);
    if (!sea) return -1;
    osom_sea_free(m->sea);
    m->sea = sea;
    return 0;
}

int osom_model_set_hydro(osom_model *m, const struct osom_hydro_db_s *db, char *err)
{
    if (m->finalized) return osom_model_fail(err, "model is finalized; cannot set the hydrodynamic database%s%s", "", "");
    osom_hydro *h = osom_hydro_new(db, m->sea, err, OSOM_ERRLEN);
    if (!h) return -1;
    osom_hydro_free(m->hydro);
    m->hydro = h;
    return 0;
}

int osom_model_nstate(const osom_model *m) { return m->nstate; }
int osom_model_nsignal(const osom_model *m) { return m->nsignal; }
int osom_model_ninput(const osom_model *m) { return m->ninput; }
const char *osom_model_state_name(const osom_model *m, int i) { return m->state_name[i]; }
const char *osom_model_state_unit(const osom_model *m, int i) { return m->state_unit[i]; }
const char *osom_model_signal_name(const osom_model *m, int i) { return m->signal_name[i]; }
const char *osom_model_signal_unit(const osom_model *m, int i) { return m->signal_unit[i]; }
const char *osom_model_input_name(const osom_model *m, int i) { return m->input_name[i]; }
const char *osom_model_input_unit(const osom_model *m, int i) { return m->input_unit[i]; }
void osom_model_initial_state(const osom_model *m, double *y0) { memcpy(y0, m->y0, (size_t)m->nstate * sizeof(double)); }
void osom_model_state_scale(const osom_model *m, double *s) { memcpy(s, m->state_scale, (size_t)m->nstate * sizeof(double)); }
int osom_model_state_slow(const osom_model *m, int i) { return m->state_slow[i]; }

int osom_model_input_range(const osom_model *m, int i, double *lo, double *hi)
{
    const osom_var_spec *v = m->input_spec[i];
    *lo = v->lo; *hi = v->hi;
    return v->lo < v->hi;
}

int osom_model_input_check(const osom_model *m, int i, double v, char *err)
{
    double lo, hi;
    if (!isfinite(v)) {
        snprintf(err, OSOM_ERRLEN, "input %s = %g is not finite", m->input_name[i], v);
        return -1;
    }
    if (osom_model_input_range(m, i, &lo, &hi) && !(v >= lo && v <= hi)) {
        snprintf(err, OSOM_ERRLEN, "input %s = %g is out of range: allowed [%g, %g] %s", m->input_name[i], v, lo, hi,
                 m->input_unit[i]);
        return -1;
    }
    return 0;
}

int osom_model_find_input(const osom_model *m, const char *name)
{
    for (int i = 0; i < m->ninput; i++)
        if (!strcmp(m->input_name[i], name)) return i;
    return -1;
}

int osom_model_nbody(const osom_model *m) { return m->nbody; }
const char *osom_model_body_name(const osom_model *m, int i) { return m->body_name[i]; }

int osom_model_body_mesh(const osom_model *m, int i, void *body, char *err, size_t n)
{
    for (int c = 0; c < m->ncomp; c++) {
        const osom_comp *C = &m->comp[c];
        if (i < C->bodyoff || i >= C->bodyoff + C->nbody) continue;
        if (!C->type->body_mesh) {
            snprintf(err, n, "%s '%s' has no mesh for its body '%s'", C->type->name, C->name,
                     C->type->bodies[i - C->bodyoff]);
            return -1;
        }
        return C->type->body_mesh(C->p, i - C->bodyoff, body, err, n);
    }
    snprintf(err, n, "no body %d", i);
    return -1;
}

int osom_model_nline(const osom_model *m)
{
    int k = 0;
    for (int c = 0; c < m->ncomp; c++)
        if (m->comp[c].type->nline && m->comp[c].type->line) k += m->comp[c].type->nline(m->comp[c].p);
    return k;
}

const struct osom_sea_s *osom_model_sea(const osom_model *m) { return m->sea; }
const osom_model *osom_data_model(const osom_data *d) { return d->m; }
