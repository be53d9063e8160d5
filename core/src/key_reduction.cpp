#include "gazebake/key_reduction.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace gazebake {
namespace {

// From kept key `from`, the farthest key `to` such that the segment from..to
// plays within the error (`fits(from, to)`): grows the reach by doubling
// while it fits, then bisects between the last fit and the first miss. Every
// answer is checked by `fits`, so the result always fits; the greedy choice
// may keep a few keys more than the fewest possible.
template <typename Fits>
std::vector<size_t> GreedyKeys(size_t count, const Fits& fits) {
  std::vector<size_t> keys;
  if (count == 0) return keys;
  keys.push_back(0);
  size_t from = 0;
  while (from + 1 < count) {
    size_t good = from + 1;  // adjacent keys always fit: nothing lies between
    size_t bad = count;      // first reach known not to fit (count: none known)
    for (size_t reach = 2; from + reach < count; reach *= 2) {
      if (!fits(from, from + reach)) {
        bad = from + reach;
        break;
      }
      good = from + reach;
    }
    if (bad == count && good != count - 1) {
      if (fits(from, count - 1)) {
        good = count - 1;
      } else {
        bad = count - 1;
      }
    }
    while (bad - good > 1) {
      const size_t mid = good + (bad - good) / 2;
      if (fits(from, mid)) {
        good = mid;
      } else {
        bad = mid;
      }
    }
    keys.push_back(good);
    from = good;
  }
  return keys;
}

// A dense key equal to a neighbour is part of a hold (eyes still on a
// region, lids open at exactly 0 or held closed): holds play exactly, so a
// segment may pass over a held key only when it holds the same value
// throughout. An open blink stays exactly open, a closed one fully closed.
bool HeldAt(const std::vector<double>& values, size_t width, size_t count, size_t k, size_t c) {
  const double v = values[k * width + c];
  return (k > 0 && values[(k - 1) * width + c] == v) ||
         (k + 1 < count && values[(k + 1) * width + c] == v);
}
bool HeldAt(const std::vector<Quat>& rotations, size_t k) {
  const Quat& q = rotations[k];
  return (k > 0 && rotations[k - 1].coeffs() == q.coeffs()) ||
         (k + 1 < rotations.size() && rotations[k + 1].coeffs() == q.coeffs());
}

size_t SegmentAt(const std::vector<double>& t, double time) {
  // The last key at or before `time`, clamped so a segment (i, i + 1) exists.
  const auto after = std::upper_bound(t.begin(), t.end(), time);
  const size_t index = after == t.begin() ? 0 : size_t(after - t.begin()) - 1;
  return std::min(index, t.size() - 2);
}

}  // namespace

double RotationAngleDeg(const Quat& a, const Quat& b) {
  const Quat d = a.conjugate() * b;
  return RadToDeg(2.0 * std::atan2(d.vec().norm(), std::fabs(d.w())));
}

Quat BlendRotations(const Quat& from, const Quat& to, double u, RotationBlend blend) {
  const Quat near = SameHemisphere(to, from);
  if (blend == RotationBlend::kSlerp) return from.slerp(u, near);
  return Quat(from.coeffs() * (1.0 - u) + near.coeffs() * u).normalized();
}

std::vector<size_t> ReduceLinearKeys(const std::vector<double>& t,
                                     const std::vector<double>& values, size_t width,
                                     double max_error) {
  assert(width > 0 && values.size() == t.size() * width && max_error > 0.0);
  // Between keys both channels are linear, so the difference is largest at a
  // dense key: checking those is exact.
  auto fits = [&](size_t from, size_t to) {
    const double span = t[to] - t[from];
    for (size_t k = from + 1; k < to; ++k) {
      const double u = (t[k] - t[from]) / span;
      for (size_t c = 0; c < width; ++c) {
        const double a = values[from * width + c];
        const double b = values[to * width + c];
        const double v = values[k * width + c];
        if (std::fabs(a + u * (b - a) - v) > max_error) return false;
        if ((a != v || b != v) && HeldAt(values, width, t.size(), k, c)) return false;
      }
    }
    return true;
  };
  return GreedyKeys(t.size(), fits);
}

std::vector<size_t> ReduceRotationKeys(const std::vector<double>& t,
                                       const std::vector<Quat>& rotations, RotationBlend blend,
                                       double max_error_deg) {
  return ReduceRotationKeys(t, rotations, blend, std::vector<double>(t.size(), max_error_deg));
}

std::vector<size_t> ReduceRotationKeys(const std::vector<double>& t,
                                       const std::vector<Quat>& rotations, RotationBlend blend,
                                       const std::vector<double>& max_error_deg_at) {
  assert(rotations.size() == t.size() && max_error_deg_at.size() == t.size());
  const size_t count = t.size();
  // Compared as |dot| >= cos(angle / 2) of unit quaternions (no trigonometry
  // per check); normalised in double first, since near 1 a norm off by 1e-7
  // (float32 keys) reads as 0.05 degrees.
  std::vector<Quat> unit(count);
  for (size_t k = 0; k < count; ++k) unit[k] = rotations[k].normalized();
  std::vector<Quat> midpoint(count > 0 ? count - 1 : 0);
  std::vector<double> cos_at(count), cos_mid(midpoint.size());
  for (size_t k = 0; k < count; ++k) cos_at[k] = std::cos(DegToRad(max_error_deg_at[k]) / 2.0);
  for (size_t k = 0; k + 1 < count; ++k) {
    midpoint[k] = BlendRotations(unit[k], unit[k + 1], 0.5, blend);
    cos_mid[k] = std::max(cos_at[k], cos_at[k + 1]);
  }
  auto fits = [&](size_t from, size_t to) {
    const double span = t[to] - t[from];
    const Quat& a = unit[from];
    const Quat b = SameHemisphere(unit[to], a);
    // Slerp as a turn about one axis: a * (cos(u theta / 2), sin(u theta / 2) axis).
    const Quat step = a.conjugate() * b;
    const double half_angle = std::atan2(step.vec().norm(), step.w());
    const Vec3 axis = half_angle > 0.0 ? Vec3(step.vec().normalized()) : Vec3::UnitX();
    auto played = [&](double u) -> Quat {
      if (blend == RotationBlend::kNlerp) {
        return Quat(a.coeffs() * (1.0 - u) + b.coeffs() * u).normalized();
      }
      const double h = u * half_angle;
      const Vec3 v = axis * std::sin(h);
      return a * Quat(std::cos(h), v.x(), v.y(), v.z());
    };
    for (size_t k = from; k < to; ++k) {
      if (k > from) {
        if (HeldAt(rotations, k) && (rotations[from].coeffs() != rotations[k].coeffs() ||
                                     rotations[to].coeffs() != rotations[k].coeffs())) {
          return false;
        }
        if (std::fabs(played((t[k] - t[from]) / span).dot(unit[k])) < cos_at[k]) return false;
      }
      const double mid = 0.5 * (t[k] + t[k + 1]);
      if (std::fabs(played((mid - t[from]) / span).dot(midpoint[k])) < cos_mid[k]) return false;
    }
    return true;
  };
  return GreedyKeys(count, fits);
}

std::vector<double> RotationErrorAround(const std::vector<double>& t,
                                        const std::vector<Quat>& rotations,
                                        const std::vector<size_t>& keys, RotationBlend blend) {
  std::vector<double> around(t.size(), 0.0);
  for (size_t s = 0; s + 1 < keys.size(); ++s) {
    const size_t from = keys[s], to = keys[s + 1];
    const double span = t[to] - t[from];
    for (size_t k = from; k < to; ++k) {
      const double at_key = RotationAngleDeg(
          BlendRotations(rotations[from], rotations[to], (t[k] - t[from]) / span, blend),
          rotations[k]);
      const double mid = 0.5 * (t[k] + t[k + 1]);
      const double at_mid = RotationAngleDeg(
          BlendRotations(rotations[from], rotations[to], (mid - t[from]) / span, blend),
          BlendRotations(rotations[k], rotations[k + 1], 0.5, blend));
      around[k] = std::max({around[k], at_key, at_mid});
      around[k + 1] = std::max(around[k + 1], at_mid);
    }
  }
  return around;
}

std::vector<std::vector<size_t>> ReduceJointKeys(const std::vector<double>& t,
                                                 const std::vector<std::vector<Quat>>& rotations,
                                                 const std::vector<int>& parents,
                                                 RotationBlend blend, double max_error_deg) {
  const size_t joints = rotations.size();
  assert(parents.size() == joints && max_error_deg > 0.0);
  // Levels from each joint down to its deepest driven descendant, itself included.
  std::vector<size_t> levels(joints, 1);
  for (size_t j = joints; j-- > 0;) {
    if (parents[j] >= 0) {
      levels[size_t(parents[j])] = std::max(levels[size_t(parents[j])], levels[j] + 1);
    }
  }
  // What the ancestors' errors use up around each key, per joint.
  std::vector<std::vector<double>> used(joints, std::vector<double>(t.size(), 0.0));
  std::vector<std::vector<size_t>> keys(joints);
  for (size_t j = 0; j < joints; ++j) {
    assert(parents[j] < int(j));
    if (parents[j] >= 0) {
      const size_t parent = size_t(parents[j]);
      const std::vector<double> parent_error =
          RotationErrorAround(t, rotations[parent], keys[parent], blend);
      for (size_t k = 0; k < t.size(); ++k) used[j][k] = used[parent][k] + parent_error[k];
    }
    std::vector<double> allowed(t.size());
    for (size_t k = 0; k < t.size(); ++k) {
      // Never zero: float rounding may use up a whole budget, and a key kept
      // on every frame plays exactly anyway.
      allowed[k] = std::max(max_error_deg - used[j][k], 0.0) / double(levels[j]) + 1e-12;
    }
    keys[j] = ReduceRotationKeys(t, rotations[j], blend, allowed);
  }
  return keys;
}

void PlayLinear(const std::vector<double>& t, const std::vector<double>& values, size_t width,
                double time, std::vector<double>& out) {
  out.assign(width, 0.0);
  if (t.size() == 1 || time <= t.front()) {
    std::copy_n(values.begin(), width, out.begin());
    return;
  }
  if (time >= t.back()) {
    std::copy_n(values.end() - ptrdiff_t(width), width, out.begin());
    return;
  }
  const size_t i = SegmentAt(t, time);
  const double u = (time - t[i]) / (t[i + 1] - t[i]);
  for (size_t c = 0; c < width; ++c) {
    const double a = values[i * width + c];
    out[c] = a + u * (values[(i + 1) * width + c] - a);
  }
}

Quat PlayRotation(const std::vector<double>& t, const std::vector<Quat>& rotations,
                  RotationBlend blend, double time) {
  if (t.size() == 1 || time <= t.front()) return rotations.front();
  if (time >= t.back()) return rotations.back();
  const size_t i = SegmentAt(t, time);
  return BlendRotations(rotations[i], rotations[i + 1], (time - t[i]) / (t[i + 1] - t[i]), blend);
}

KeyError LinearKeyError(const std::vector<double>& dense_t, const std::vector<double>& dense,
                        const std::vector<double>& reduced_t, const std::vector<double>& reduced,
                        size_t width, const std::vector<double>& times) {
  KeyError error;
  std::vector<double> a, b;
  for (double time : times) {
    PlayLinear(dense_t, dense, width, time, a);
    PlayLinear(reduced_t, reduced, width, time, b);
    for (size_t c = 0; c < width; ++c) {
      const double difference = std::fabs(a[c] - b[c]);
      if (difference > error.worst) error = {difference, time};
    }
  }
  return error;
}

KeyError RotationKeyError(const std::vector<double>& dense_t, const std::vector<Quat>& dense,
                          const std::vector<double>& reduced_t, const std::vector<Quat>& reduced,
                          RotationBlend blend, const std::vector<double>& times) {
  KeyError error;
  for (double time : times) {
    const double difference = RotationAngleDeg(PlayRotation(dense_t, dense, blend, time),
                                               PlayRotation(reduced_t, reduced, blend, time));
    if (difference > error.worst) error = {difference, time};
  }
  return error;
}

}  // namespace gazebake
