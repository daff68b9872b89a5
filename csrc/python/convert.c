/* convert.c - what every file of the extension uses: NumPy's C-API table (this
 * file holds it and imports it for module.c), ValueError with printf
 * formatting, and a C vector copied into a new NumPy array.                */
#define OSOM_PY_IMPORT_ARRAY
#include "pyosom.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void osom_py_value_error(const char *fmt, ...)
{
    char buf[OSOM_ERRLEN];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    PyErr_SetString(PyExc_ValueError, buf);
}

PyObject *osom_py_vector(const double *v, npy_intp n)
{
    PyObject *a = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    if (a && n) memcpy(PyArray_DATA((PyArrayObject *)a), v, (size_t)n * sizeof(double));
    return a;
}

PyArrayObject *osom_py_grid_new(const char *what, int nx, int ny)
{
    if (nx < 1 || ny < 1 || nx > 100000 || ny > 100000 || (long)nx * ny > 10000000) {
        osom_py_value_error("%s: nx = %d, ny = %d out of range: allowed whole numbers >= 1, nx ny <= 1e7", what, nx, ny);
        return NULL;
    }
    npy_intp dims[2] = {ny, nx};
    return (PyArrayObject *)PyArray_SimpleNew(2, dims, NPY_DOUBLE);
}

int osom_py_numpy_import(void)
{
    import_array1(-1);
    return 0;
}
