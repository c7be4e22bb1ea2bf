#pragma once
// Conversions between Eigen and Bullet types, for the translation units that use Bullet (the vehicle
// dynamics and the Bullet collision backend). Include only where Bullet headers are available
// (targets linking auvlab::bullet, which defines BT_USE_DOUBLE_PRECISION).

#include <LinearMath/btTransform.h>

#include "auvlab/common/math.h"

namespace auvlab::bullet {

inline btVector3 toBt(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
inline Vec3 fromBt(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}
inline btQuaternion toBt(const Quat& q) {
  return {q.x(), q.y(), q.z(), q.w()};
}
inline btTransform toBt(const Iso3& X) {
  return btTransform(toBt(Quat(X.linear())), toBt(Vec3(X.translation())));
}
inline Iso3 fromBt(const btTransform& T) {
  const btQuaternion r = T.getRotation();
  return makePose(fromBt(T.getOrigin()), Quat(r.w(), r.x(), r.y(), r.z()).toRotationMatrix());
}

}  // namespace auvlab::bullet
