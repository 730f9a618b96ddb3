// Conversions between tvsim's Eigen types and Bullet's (double precision build).
#pragma once

#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

#include "tvsim/types.h"

namespace tvsim {

inline btVector3 to_bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Vec3 from_bt(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
inline btQuaternion to_bt(const Quat& q) { return btQuaternion(q.x(), q.y(), q.z(), q.w()); }
inline Quat from_bt(const btQuaternion& q) { return Quat(q.w(), q.x(), q.y(), q.z()); }

}  // namespace tvsim
