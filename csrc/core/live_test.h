/* live_test.h - the paced run's (live.c) hooks for the C tests alone
 * (csrc/tests/test_core.c): not in live.h, so the public interface has no
 * mutable global.  Nothing else includes this header.                     */
#ifndef OSOM_LIVE_TEST_H
#define OSOM_LIVE_TEST_H

#include <stddef.h>
#include "live.h"

/* The allocator of the run's records (realloc): the tests set it to inject
 * an out-of-memory.  Called when the records grow (their capacity doubles),
 * never in the right-hand side or per frame.                              */
extern void *(*osom_live_realloc)(void *p, size_t n);
/* 1 once a stop has been asked (osom_live_stop has set the halt the solver
 * polls), else 0: for tests that need the stop to be under way           */
int osom_live_stopping(const osom_live *L);

#endif
