"""3-vector arithmetic on tuples of floats, for code that runs at every plant step.

numpy's per-call cost (1-15 µs) dominates on 3-vectors; these are plain float arithmetic.
Matrices are row-major sequences of three rows.
"""


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(k, a):
    return (k * a[0], k * a[1], k * a[2])


def mat_vec(R, v):
    """R·v."""
    return (dot(R[0], v), dot(R[1], v), dot(R[2], v))


def mat_t_vec(R, v):
    """Rᵀ·v."""
    return (R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
            R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
            R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2])
