"""Small dense products for the compiled kernels (loops: numba then needs no BLAS for 6 x 6 matrices)."""
import numpy as np

from .jit import kernel


@kernel
def matvec(A, x):
    """A x for a matrix A (n, m) and a vector x (m,), as a new array."""
    out = np.empty(A.shape[0])
    matvec_into(A, x, out)
    return out


@kernel
def matvec_into(A, x, out):
    """A x into out (n,), for a matrix A (n, m) and a vector x (m,)."""
    n, m = A.shape
    for i in range(n):
        acc = 0.0
        for j in range(m):
            acc += A[i, j] * x[j]
        out[i] = acc
