#pragma once
// Fewer keys with a guaranteed error (docs/key-reduction.md).
//
// A dense channel has a key on every output frame (and a blink channel also
// where each blink is fully closed); a player blends between keys. Reduction
// keeps the subset of those keys that plays within a stated error of the dense
// channel at every instant: the metric is the **key error**, the largest
// difference at any time between the reduced and the dense channel, each
// played as its consumer plays it (rotation: the angle between the two
// rotations, degrees; weights: the largest absolute difference of any
// component). Keys stay on frames, so an animator sees them on whole frames.
// Holds play exactly: where the dense channel holds a value (a key equal to
// its neighbour: eyes still, lids exactly open or held closed), so does the
// reduced one.
//
// The choice is greedy (from each kept key, the farthest key the next segment
// can reach), checked exactly at every dense key inside a segment and, for
// rotations, at the midpoint between dense keys too (two slerped arcs are
// furthest apart near a key of either; the midpoints cover the arc between).
#include <cstddef>
#include <vector>

#include "gazebake/gaze_math.h"

namespace gazebake {

// How a consumer blends between two rotation keys.
enum class RotationBlend {
  kSlerp,  // glTF LINEAR rotation: constant speed along the shorter arc
  kNlerp,  // Blender's quaternion F-curves: components linearly, then normalised
};

inline constexpr double kDefaultMaxRotationErrorDeg = 0.05;
inline constexpr double kDefaultMaxWeightError = 0.005;

// The keys to keep, as ascending indices into the dense keys; the first and
// the last are always kept. Preconditions: `t` strictly increasing, one entry
// per key (`values` holds `width` numbers per key), max_error > 0.
std::vector<size_t> ReduceLinearKeys(const std::vector<double>& t,
                                     const std::vector<double>& values, size_t width,
                                     double max_error);
std::vector<size_t> ReduceRotationKeys(const std::vector<double>& t,
                                       const std::vector<Quat>& rotations, RotationBlend blend,
                                       double max_error_deg);
// The same with an allowance per dense key (between two keys the smaller of theirs).
std::vector<size_t> ReduceRotationKeys(const std::vector<double>& t,
                                       const std::vector<Quat>& rotations, RotationBlend blend,
                                       const std::vector<double>& max_error_deg_at);
// The error a reduced rotation channel plays with around each dense key: the
// larger of the error at the key and at the midpoints beside it.
std::vector<double> RotationErrorAround(const std::vector<double>& t,
                                        const std::vector<Quat>& rotations,
                                        const std::vector<size_t>& keys, RotationBlend blend);

// A skeleton's driven joints: each joint's local rotations, and the index of
// the driven joint it hangs from (-1: none; parents before children). A
// joint's world rotation carries the errors of those above it (the angle
// between rotations is invariant, so errors add along a chain at most), so the
// budget is shared down each chain at every instant: a joint gets what its
// ancestors left, divided among it and the levels below it. Every joint's
// world rotation (an eye's gaze included) then stays within `max_error_deg`.
std::vector<std::vector<size_t>> ReduceJointKeys(const std::vector<double>& t,
                                                 const std::vector<std::vector<Quat>>& rotations,
                                                 const std::vector<int>& parents,
                                                 RotationBlend blend, double max_error_deg);

// Angle between two rotations, degrees (q and -q are one rotation); accurate
// for small angles.
double RotationAngleDeg(const Quat& a, const Quat& b);
Quat BlendRotations(const Quat& from, const Quat& to, double u, RotationBlend blend);

// A channel as its consumer plays it at `time`: blended between the keys
// around it, held before the first and after the last.
void PlayLinear(const std::vector<double>& t, const std::vector<double>& values, size_t width,
                double time, std::vector<double>& out);
Quat PlayRotation(const std::vector<double>& t, const std::vector<Quat>& rotations,
                  RotationBlend blend, double time);

// The key error of a reduced channel against its dense channel, sampled at
// `times`: the worst difference and the first time it occurs.
struct KeyError {
  double worst = 0.0;
  double at_t = 0.0;
};
KeyError LinearKeyError(const std::vector<double>& dense_t, const std::vector<double>& dense,
                        const std::vector<double>& reduced_t, const std::vector<double>& reduced,
                        size_t width, const std::vector<double>& times);
KeyError RotationKeyError(const std::vector<double>& dense_t, const std::vector<Quat>& dense,
                          const std::vector<double>& reduced_t, const std::vector<Quat>& reduced,
                          RotationBlend blend, const std::vector<double>& times);

// Picks the entries at `keys` (indices from a Reduce* function).
template <typename T>
std::vector<T> KeepKeys(const std::vector<T>& dense, const std::vector<size_t>& keys,
                        size_t width = 1) {
  std::vector<T> kept;
  kept.reserve(keys.size() * width);
  for (size_t key : keys) {
    for (size_t c = 0; c < width; ++c) kept.push_back(dense[key * width + c]);
  }
  return kept;
}

}  // namespace gazebake
