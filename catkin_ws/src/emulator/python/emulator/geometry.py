"""Poses as the Python device API hands them: ((x, y, z), (qx, qy, qz, qw))."""
import math


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q, v):
    x, y, z, _ = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), quat_conj(q))
    return (x, y, z)


def compose(a, b):
    """a * b: pose b expressed in frame a, returned in a's parent frame."""
    (pa, qa), (pb, qb) = a, b
    r = rotate(qa, pb)
    return ((pa[0] + r[0], pa[1] + r[1], pa[2] + r[2]), quat_mul(qa, qb))


def inverse(a):
    p, q = a
    qi = quat_conj(q)
    r = rotate(qi, p)
    return ((-r[0], -r[1], -r[2]), qi)


def quat_from_yaw(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))
