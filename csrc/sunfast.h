/* sunfast.h - compiled kernels for SUNDIALS' serial vector and sparse matrix
 * operations (sunfast.c).  Internal to the C core.                          */
#ifndef OSOM_SUNFAST_H
#define OSOM_SUNFAST_H
#include <sundials/sundials_nvector.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_linearsolver.h>

/* the null communicator of SUNContext_Create: SUN_COMM_NULL from SUNDIALS 7 */
#if SUNDIALS_VERSION_MAJOR >= 7
#define OSOM_COMM_NULL SUN_COMM_NULL
#else
#define OSOM_COMM_NULL NULL
#endif

/* Put the compiled kernels in a serial vector's operation table (its clones
 * copy the table).  Other vector types are left as they are.               */
void osom_fast_vector_ops(N_Vector v);

/* The same for a dense matrix's copy, zero and A = c A + I. */
void osom_fast_dense_ops(SUNMatrix A);

/* The same for the setup (LU) and solve of a SUNLinSol_Dense solver: call it
 * only with one made by SUNLinSol_Dense.                                   */
void osom_fast_dense_solver(SUNLinearSolver S);

#ifdef OSOM_HAVE_KLU
/* The same for a sparse matrix's copy, zero and A = c A + I. */
void osom_fast_sparse_ops(SUNMatrix A);
#endif
#endif
