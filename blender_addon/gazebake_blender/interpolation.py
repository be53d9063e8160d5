"""Reading the frames between evaluated ones (bpy-free: numpy only), so a
bake evaluates the scene at some frames and interpolates the rest within
stated errors.

A transform is ten numbers: location (3), rotation as a quaternion w, x, y,
z (4) and scale (3); a row holds the transforms a frame samples, side by
side. Interpolation is piecewise cubic Hermite per number, with tangents
that follow smooth motion closely (fourth order) and do not overshoot a
step, so a jump costs evaluations at the frames around it only. Quaternions are put on the side of the one before first, and
normalised after."""
import math

import numpy



class Tolerances:
    """The errors a sampled transform may have (the check error: an
    evaluated frame against the interpolation from the evaluated frames
    around it), from the rotation error allowed: a position as far off as
    that angle seen from one scene unit (a metre) away, a scale off by the
    angle in radians; and a key of an animation channel (radians, quaternion
    components, scene units or scale) off its curve's interpolation by as
    much."""

    def __init__(self, rotation_deg):
        self.rotation = math.radians(rotation_deg)
        self.position = self.rotation
        self.scale = self.rotation
        self.channel = self.rotation


WIDTH = 10  # numbers per transform
_ROTATION = slice(3, 7)


def _slopes(x, y):
    """Tangents of y (K, D) at the increasing x (K,): each the slope at that
    frame of the quartic through it and two neighbours either side (exact
    for quartics, so Hermite interpolation is fourth order on smooth
    motion); beside the ends that of the parabola through it and one either
    side (Bessel's), at the ends that of the parabola through the end and
    the next two (_end_slope). Then limited to three
    times the smaller secant beside it (Hyman's filter: no overshoot where
    the motion is monotone, none beside a step)."""
    h = numpy.diff(x)[:, None]
    secant = numpy.diff(y, axis=0) / h
    slopes = numpy.empty_like(y)
    slopes[0], slopes[-1] = secant[0], secant[-1]
    if len(x) < 3:
        return slopes
    slopes[0] = _end_slope(h[0], h[1], secant[0], secant[1])
    slopes[-1] = _end_slope(h[-1], h[-2], secant[-1], secant[-2])
    left, right = secant[:-1], secant[1:]
    h_left, h_right = h[:-1], h[1:]
    slopes[1:-1] = (h_right * left + h_left * right) / (h_left + h_right)
    if len(x) > 4:
        # The derivative of the Lagrange quartic at its middle node.
        k = numpy.arange(2, len(x) - 2)
        slope = numpy.zeros((len(k), y.shape[1]))
        for j in (-2, -1, 1, 2):
            weight = 1.0 / (x[k + j] - x[k])
            for m in (-2, -1, 1, 2):
                if m != j:
                    weight = weight * (x[k] - x[k + m]) / (x[k + j] - x[k + m])
            slope += weight[:, None] * (y[k + j] - y[k])
        slopes[2:-2] = slope
    limit = 3.0 * numpy.minimum(numpy.abs(left), numpy.abs(right))
    slopes[1:-1] = numpy.clip(slopes[1:-1], -limit, limit)
    return slopes


def _end_slope(h0, h1, d0, d1):
    """The slope at an end (Fritsch and Carlson's rule, as scipy's PCHIP):
    the parabola's through the end and the next two frames, zero where it
    points against the secant beside, and at most three times that secant
    where the secants differ in sign."""
    slope = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    slope = numpy.where(numpy.sign(slope) != numpy.sign(d0), 0.0, slope)
    steep = (numpy.sign(d0) != numpy.sign(d1)) & (numpy.abs(slope) > numpy.abs(3.0 * d0))
    return numpy.where(steep, 3.0 * d0, slope)


def cubic(x, y, at, breaks=()):
    """y (K, D) given at the increasing frames x (K,, K >= 2), read at the
    frames `at` (Q,) within [x[0], x[-1]]: (Q, D). At the frames `breaks`
    (those among x) the motion may bend (a key of the animation): each
    side's tangents are taken from that side's frames alone."""
    x = numpy.asarray(x, dtype=float)
    y = numpy.asarray(y, dtype=float)
    at = numpy.asarray(at, dtype=float)
    cuts = {0, len(x) - 1}
    for frame in breaks:
        i = int(numpy.searchsorted(x, frame))
        if i < len(x) and x[i] == frame:
            cuts.add(i)
    cuts = sorted(cuts)
    leaving, arriving = numpy.empty_like(y), numpy.empty_like(y)  # each knot's slope into the next, from the last
    for first, last in zip(cuts, cuts[1:]):
        slopes = _slopes(x[first:last + 1], y[first:last + 1])
        leaving[first:last], arriving[first + 1:last + 1] = slopes[:-1], slopes[1:]
    k = numpy.clip(numpy.searchsorted(x, at, side="right") - 1, 0, len(x) - 2)
    h = (x[k + 1] - x[k])[:, None]
    s = (at - x[k])[:, None] / h
    s2, s3 = s * s, s * s * s
    return ((2.0 * s3 - 3.0 * s2 + 1.0) * y[k] + (s3 - 2.0 * s2 + s) * h * leaving[k] +
            (-2.0 * s3 + 3.0 * s2) * y[k + 1] + (s3 - s2) * h * arriving[k + 1])


def aligned(rows):
    """rows (K, 10 T) in frame order with each quaternion on the side of the
    one before it (q and -q are one rotation), so their components vary
    smoothly: a copy."""
    rows = numpy.array(rows, dtype=float)
    for first in range(0, rows.shape[1], WIDTH):
        q = rows[:, first + 3:first + 7]
        flips = numpy.einsum("ij,ij->i", q[1:], q[:-1]) < 0.0
        sign = numpy.concatenate(([1.0], numpy.cumprod(numpy.where(flips, -1.0, 1.0))))
        q *= sign[:, None]
    return rows


def normalised(rows):
    """rows (Q, 10 T) with each quaternion of unit length, in place."""
    for first in range(0, rows.shape[1], WIDTH):
        q = rows[:, first + 3:first + 7]
        q /= numpy.linalg.norm(q, axis=1)[:, None]
    return rows


def rotation_angles(p, q):
    """The angles (radians) of the rotations between the quaternions p and q
    (Q, 4), normalised here. Twice the angle between them as 4-vectors, from
    atan2 of their difference and sum: arccos of their dot product would
    turn the float32 rounding of Blender's quaternions into 0.03 degrees."""
    p = p / numpy.linalg.norm(p, axis=1)[:, None]
    q = q / numpy.linalg.norm(q, axis=1)[:, None]
    q = q * numpy.where(numpy.einsum("ij,ij->i", p, q) < 0.0, -1.0, 1.0)[:, None]
    return 4.0 * numpy.arctan2(numpy.linalg.norm(p - q, axis=1), numpy.linalg.norm(p + q, axis=1))


def within_tolerance(predicted, actual, tolerances):
    """Per row of predicted and actual (Q, 10 T): whether every transform's
    location, rotation and scale are within the tolerances."""
    predicted, actual = numpy.asarray(predicted, dtype=float), numpy.asarray(actual, dtype=float)
    ok = numpy.ones(len(actual), dtype=bool)
    for first in range(0, actual.shape[1], WIDTH):
        p, a = predicted[:, first:first + WIDTH], actual[:, first:first + WIDTH]
        angle = rotation_angles(p[:, _ROTATION], a[:, _ROTATION])
        ok &= numpy.linalg.norm(p[:, 0:3] - a[:, 0:3], axis=1) <= tolerances.position
        ok &= angle <= tolerances.rotation
        ok &= numpy.max(numpy.abs(p[:, 7:10] - a[:, 7:10]), axis=1) <= tolerances.scale
    return ok


def channel_misses(knots, knot_values, key_frames, key_values, tolerance):
    """The key frames of one animation channel where the
    channel's value differs from its cubic interpolation through its values
    at the knots by more than tolerance: motion there that the
    evaluated frames would not show."""
    if len(key_frames) == 0:
        return []
    predicted = cubic(knots, numpy.asarray(knot_values, dtype=float)[:, None], key_frames)[:, 0]
    off = numpy.abs(predicted - numpy.asarray(key_values, dtype=float)) > tolerance
    return [float(f) for f in numpy.asarray(key_frames, dtype=float)[off]]
