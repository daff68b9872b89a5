/* comp.h - the interface every physical component implements. */
/* A component is a small pure function of (const parameters, its own state,
 * the pressures of the hydraulic nodes on its ports, signals from linked
 * components, external inputs).  It returns the flows it draws from each port
 * node, the chamber volumes it adds to those nodes, its state derivatives and
 * the output signals that linked components read.  It allocates nothing and
 * keeps no globals; the core (core/layout.c, core/rhs.c) owns the state vector and connects the ports.
 *
 * Sign convention: q[i] > 0 is flow LEAVING port node i INTO the component.
 * Pressures are absolute (Pa); the tank is usually 1e5 Pa.
 */
#ifndef OSOM_COMP_H
#define OSOM_COMP_H

#include <stddef.h>

#define OSOM_MAX_PORTS   4
#define OSOM_MAX_LINKS   8
#define OSOM_MAX_ARRAY   16     /* longest array parameter (schedules)        */
#define OSOM_ERRLEN      1024   /* room for a solver failure's diagnosis */
#define OSOM_MAX_BREAKS  (8 * OSOM_MAX_ARRAY)   /* breakpoints one component may have */

/* One parameter of a component type.  Array parameters (len > 1) occupy
 * 1 + len doubles in the parameter vector: [count, v0, v1, ...].           */
typedef struct {
    const char *name;      /* parameter name, lower_snake                    */
    const char *unit;      /* SI unit, "-" if none (may hold OSOM_UNIT_LINK) */
    double      def;       /* default value (scalar params)                  */
    double      lo, hi;    /* allowed range                                  */
    int         lo_open;   /* 1: lo excluded (value must be > lo)            */
    int         len;       /* 1 scalar, >1 array of at most len entries      */
    const char *doc;       /* one line                                       */
    int         tunable;   /* 1: may change between steps of a built model
                            * (osom_data_tune_param): a scalar that only the
                            * evaluation (eval, outputs, jac) and check read;
                            * 0 (fixed): read when the model is built (init,
                            * breaks, nstates, nwork, meshes, the Jacobian
                            * pattern) or derived there                      */
} osom_param_spec;

/* A unit that holds OSOM_UNIT_LINK stands for the unit of the output the
 * component's first link reads: a controller's error is in its actuator's
 * position unit, m on a rod, rad on a slew ("[link] s" for its integral).
 * The core replaces it in the model's state and signal units when the model
 * is finalised (core/layout.c), osom.Case.param_unit in a parameter's.     */
#define OSOM_UNIT_LINK "[link]"

/* One named variable (state, recorded signal, output or input). */
typedef struct {
    const char *name;      /* local name, e.g. "x", "p_a"                    */
    const char *unit;      /* SI unit (may hold OSOM_UNIT_LINK)              */
    double      scale;     /* typical magnitude: absolute tolerance = rtol*scale */
    const char *doc;       /* one line: what it is, its frame or sign convention
                              where one matters, what a quadrature integrates
                              (osom.component_types(), osom params --columns) */
    int         quad;      /* states only: 1 = bookkeeping integral that no
                              derivative depends on (a quadrature, kept out of
                              the Newton system)                             */
    int         slow;      /* states only: 1 = slow time scale (the vessel's
                              pose, the DP), the multirate method's slow part */
    double      lo, hi;    /* inputs only: the allowed range (lo < hi), set
                              values outside it are refused; 0, 0: any finite */
} osom_var_spec;

/* The outputs of the link block (the crane_vessel reads fx..mz, tau1..tau3,
 * f_winch, m_winch from every link) that a component leaves at zero, with
 * the scale of its other outputs.                                           */
#define OSOM_ZERO_HULL_LOADS(scale)                                                                   \
    {"fx", "N", scale, "force on the hull: zero"}, {"fy", "N", scale, "force on the hull: zero"},   \
    {"fz", "N", scale, "force on the hull: zero"}, {"mx", "N m", scale, "moment on the hull: zero"}, \
    {"my", "N m", scale, "moment on the hull: zero"}, {"mz", "N m", scale, "moment on the hull: zero"}
#define OSOM_ZERO_JOINT_TORQUES(scale)                                                                \
    {"tau1", "N m", scale, "joint torque: zero"}, {"tau2", "N m", scale, "joint torque: zero"},     \
    {"tau3", "N m", scale, "joint torque: zero"}
#define OSOM_ZERO_WINCH(scale)                                                                        \
    {"f_winch", "N", scale, "winch drum force: zero (a hydraulic winch's output)"},                 \
    {"m_winch", "kg", scale, "winch reflected mass: zero (a hydraulic winch's output)"}

/* The variables every non-tank node has (core/layout.c names them NODE.NAME):
 * states p, v_comp, e_comp and signals beta, volume, with their docs.       */
extern const osom_var_spec osom_node_states[3];
extern const osom_var_spec osom_node_signals[2];

/* Fluid properties shared by all nodes of a simulator. */
typedef struct {
    double rho;            /* density (kg/m^3)                               */
    double nu;             /* kinematic viscosity (m^2/s)                    */
    double p_tank;         /* tank / reference pressure (Pa, absolute)       */
    int    variable_beta;  /* 0: constant beta, 1: eq. 6.4                   */
    double beta;           /* constant bulk modulus (Pa)                     */
    double beta_f;         /* fluid bulk modulus in eq. 6.4 (Pa)             */
    double beta_wall;      /* pipe/wall bulk modulus in eq. 6.4 (Pa)         */
    double air_ratio;      /* n = V_gas / V_fluid                            */
    double p_min;          /* pressure floor of the compliance laws (Pa)     */
    double p_cav;          /* below it the constant modulus collapses (Pa)   */
    double dp_lam;         /* orifice laminar transition pressure (Pa)       */
} osom_fluid;

/* Everything a component sees during one evaluation. */
typedef struct {
    double            t;     /* time (s)                                     */
    const double     *p;     /* parameters                                   */
    const double     *x;     /* own states (nx)                              */
    double           *dx;    /* own state derivatives (nx)                   */
    const double     *pn;    /* absolute pressures of the port nodes (nports)*/
    double           *q;     /* flow leaving each port node into it (nports) */
    double           *vol;   /* chamber volume added to each port node       */
    double           *dvol;  /* rate of that volume (m^3/s)                  */
    double           *cap;   /* extra capacitance dV/dp on each port (m^3/Pa)*/
    const double     *in;    /* signals gathered from links (nin)            */
    int               nin;   /* number of linked signals                     */
    const double     *u;     /* external inputs (set_input)                  */
    double           *out;   /* outputs read by linked components (nout)     */
    double           *sig;   /* recorded signals (nsig) or NULL              */
    const osom_fluid *fluid;
    const struct osom_sea_s *sea; /* the model's sea, or NULL (calm water)  */
    const struct osom_hydro_s *hydro; /* the model's BEM database (marine/hydro_db.h), or NULL */
    double           *work;  /* scratch of nwork(p) doubles, owned by the data */
} osom_io;

struct osom_jac_local_s;                 /* below */
struct osom_hydro_s;

/* A component type: its name table and its functions. */
typedef struct {
    const char *name;                    /* type name, e.g. "cylinder"       */
    const char *doc;                     /* one line                          */
    int level;                           /* outputs evaluated in level order  */
    int nports;  const char *const *ports;
    int np;      const osom_param_spec *params;
    int nx;      const osom_var_spec *states;
    int nsig;    const osom_var_spec *signals;
    int nout;    const osom_var_spec *outs;
    int nu;      const osom_var_spec *inputs;
    int min_links, max_links;            /* how many links it takes          */
    const char *link_out;                /* which output of linked comps it reads */
    int link_width;                      /* consecutive outputs read per link (0 = 1) */
    /* cross-parameter checks; returns 0 or writes a message and returns -1 */
    int  (*check)(const double *p, char *err, size_t n);
    /* initial state from parameters */
    void (*init)(const double *p, double *x0);
    /* outputs for linked components (may read io->in of lower levels) */
    void (*outputs)(osom_io *io);
    /* flows, volumes, capacitances, derivatives, signals */
    void (*eval)(osom_io *io);
    /* times at which its inputs jump (schedules); returns how many (<= max) */
    int  (*breaks)(const double *p, double *tb, int max);
    /* scratch doubles eval needs (panel points, ...); NULL = none */
    int  (*nwork)(const double *p);
    /* states this instance uses, a prefix of the states table (at most nx);
     * NULL = nx.  Lets one type carry a stated number of wire segments.    */
    int  (*nstates)(const double *p);
    /* rigid bodies for animation: names (a prefix of nbody_max used, count
     * from nbodies(p), NULL = all), and their world poses in {n}: 12 doubles
     * per body, R (body -> {n}, row-major 3x3) then the origin r (3).        */
    int nbody_max; const char *const *bodies;
    int  (*nbodies)(const double *p);
    void (*poses)(const osom_io *io, double *pose);
    /* the mesh of body k in its own coordinates: fills *(osom_body *)body
     * (mesh.h); 0, or -1 and a message; NULL = no mesh                  */
    int  (*body_mesh)(const double *p, int k, void *body, char *err, size_t n);
    /* a polyline to draw (a wire): how many points, and where they are in {n} */
    int  (*nline)(const double *p);
    void (*line)(const osom_io *io, double *xyz);
    /* after the user's initial values (set[k] = 1 for state k) are in x:
     * make the other states consistent with them (a payload hanging below
     * a tip that was moved, ...); 0, or -1 and a message; NULL = none     */
    int  (*settle)(const double *p, double *x, const unsigned char *set, char *err, size_t n);
    /* checks of the initial state against the model's sea (water depth, ...);
     * sea may be NULL (calm, deep water); NULL = none                       */
    int  (*check_sea)(const double *p, const double *x0, const struct osom_sea_s *sea, char *err, size_t n);
    /* checks against the model's hydrodynamic database (NULL: it has none);
     * 0, or -1 and a message; NULL = none                                   */
    int  (*check_hydro)(const double *p, const struct osom_hydro_s *hydro, char *err, size_t n);
    /* the typical magnitude of own state k (its absolute tolerance over
     * rtol, the floor of its difference-quotient increment) where it depends
     * on the database (hydro may be NULL: none); NULL = the state table's  */
    double (*state_scale)(const double *p, const struct osom_hydro_s *hydro, int k);
    /* Jacobian structure for the sparse Newton matrix (core/pattern.c).  state_deps:
     * the own states the derivative of own state r reads (own[q] = 1, own
     * is zeroed by the caller) and whether it also reads the ports or links
     * (return 1); out_deps: the same for output k.  hydro: the model's
     * database (NULL: none; the radiation memory's pattern is its matrices'
     * nonzeros).  NULL: everything may read everything, which is always
     * safe; a missing entry is not (the Newton matrix would lack it).
     * state_scale, state_deps and out_deps run after check_hydro passed
     * (core/layout.c), so a type whose check_hydro demands a database may
     * read it there unguarded (radiation_type.c).                           */
    int  (*state_deps)(const double *p, const struct osom_hydro_s *hydro, int r, unsigned char *own);
    int  (*out_deps)(const double *p, const struct osom_hydro_s *hydro, int k, unsigned char *own);
    /* Analytic local partial derivatives (solver.jacobian = 'analytic'): io
     * as for eval (sig NULL); fills jl->J, zeroed by the caller, with the
     * derivatives of every result of outputs and eval with respect to every
     * local input (the layout is osom_jac_local's).  Rows of quadrature
     * states may be left zero.  NULL: core/jacobian.c differences the component alone. */
    void (*jac)(osom_io *io, struct osom_jac_local_s *jl);
    /* states the model holds only within a stated range: nlimit pairs {own
     * state, parameter}, |x[state]| <= p[param] (the vessel's roll and pitch,
     * its small-angle model; the parameter must be fixed, not tunable).  The
     * integrators check them at every step (sim_internal.h's osom_limit_find)
     * and stop a run that passes one with an error naming the state, the
     * time and the parameter.  0 = none.                                     */
    int nlimit; const int (*limits)[2];
} osom_comp_type;

/* A component's local Jacobian, column-major with leading dimension nrow.
 * Rows: dx (nx), then q, vol, dvol and cap of each port (nports each), then
 * out (nout).  Columns: x (nx), pn (nports), in (nin).  The OSOM_JR_* and
 * OSOM_JC_* macros give the row and column indices, OSOM_J the entry.      */
typedef struct osom_jac_local_s {
    double *J;
    int nrow, ncol, nx, np, nout, nin;
} osom_jac_local;

#define OSOM_J(jl, r, c)     ((jl)->J[(size_t)(c) * (size_t)(jl)->nrow + (size_t)(r)])
#define OSOM_JR_DX(jl, k)    (k)
#define OSOM_JR_Q(jl, j)     ((jl)->nx + (j))
#define OSOM_JR_VOL(jl, j)   ((jl)->nx + (jl)->np + (j))
#define OSOM_JR_DVOL(jl, j)  ((jl)->nx + 2 * (jl)->np + (j))
#define OSOM_JR_CAP(jl, j)   ((jl)->nx + 3 * (jl)->np + (j))
#define OSOM_JR_OUT(jl, k)   ((jl)->nx + 4 * (jl)->np + (k))
#define OSOM_JC_X(jl, k)     (k)
#define OSOM_JC_P(jl, j)     ((jl)->nx + (j))
#define OSOM_JC_IN(jl, k)    ((jl)->nx + (jl)->np + (k))

/* Offset of parameter i within a parameter vector, total length, and the
 * index of a parameter by name (-1: none) (comp.c).  The table of every
 * type is core/names.h. */
int osom_param_offset(const osom_comp_type *T, int i);
int osom_param_size(const osom_comp_type *T);
int osom_param_index(const osom_comp_type *T, const char *name);
/* appends ", name" (or name first) to the list in buf (capacity cap, current
 * length len) and returns the new length; a name that does not fit ends the
 * list with "...", after which further names are ignored.  Never writes past
 * buf[cap - 1]; buf stays NUL-terminated.                                   */
size_t osom_names_append(char *buf, size_t cap, size_t len, const char *name);

#endif
