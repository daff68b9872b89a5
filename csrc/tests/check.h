/* check.h - the tiny test framework shared by the C unit tests.
 * CHECK(cond, fmt, ...), CHECK_CLOSE(a, b, rtol, atol, fmt, ...), SECTION(name);
 * n_pass / n_fail count the checks; each test program prints them last.   */
#ifndef OSOM_TEST_CHECK_H
#define OSOM_TEST_CHECK_H

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>

static int n_pass, n_fail;
static const char *current = "";

static void check_(int ok, const char *file, int line, const char *fmt, ...)
{
    if (ok) { n_pass++; return; }
    n_fail++;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "FAIL %s:%d [%s] ", file, line, current);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
}

/* CHECK(cond, "what"): a plain condition */
#define CHECK(cond, ...) check_(!!(cond), __FILE__, __LINE__, __VA_ARGS__)

/* |a - b| <= atol + rtol |b|, and both finite */
static int close_to(double a, double b, double rtol, double atol)
{
    return isfinite(a) && isfinite(b) && fabs(a - b) <= atol + rtol * fabs(b);
}
static void close_check_(double a, double b, double rtol, double atol, const char *file, int line,
                         const char *fmt, ...)
{
    if (close_to(a, b, rtol, atol)) { n_pass++; return; }
    char what[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    check_(0, file, line, "%s: got %.17g, expected %.17g (rel err %.3g)", what, a, b,
           b != 0 ? fabs(a - b) / fabs(b) : fabs(a));
}
/* CHECK_CLOSE(a, b, rtol, atol, "what", ...): a numeric comparison */
#define CHECK_CLOSE(a, b, rtol, atol, ...) close_check_((a), (b), (rtol), (atol), __FILE__, __LINE__, __VA_ARGS__)

#define SECTION(name) (current = (name))

/* ---- seeded random numbers (64-bit LCG, Knuth's MMIX constants) ------------
 * Each test file may #define CHECK_SEED before including this header.        */
#ifndef CHECK_SEED
#define CHECK_SEED 0x9e3779b97f4a7c15ull
#endif
static uint64_t lcg = CHECK_SEED;

/* uniform in [lo, hi) from the top 53 bits */
static inline double urand(double lo, double hi)
{
    lcg = lcg * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * (double)(lcg >> 11) * (1.0 / 9007199254740992.0);
}
static inline void urand_vec(double *x, int n, double lo, double hi)
{
    for (int i = 0; i < n; i++) x[i] = urand(lo, hi);
}

/* print the closing line CI reads ("N passed, M failed") and give the exit status */
static int check_summary(void)
{
    printf("%d passed, %d failed\n", n_pass, n_fail);
    fflush(stdout);
    return n_fail ? 1 : 0;
}

#endif
