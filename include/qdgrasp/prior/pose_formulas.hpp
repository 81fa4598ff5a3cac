// qdgrasp/prior/pose_formulas.hpp: the closed-form gripper base poses of the paper's priors
// (protocol 6.2, 6.3, 6.5), as pure functions of their parameters. The prior classes (prior.hpp)
// map genes onto these parameters; keeping the geometry here lets it be checked exactly
// against the seed's golden values. All poses are in the object's COM frame.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp::prior {

using Isometry3 = Eigen::Isometry3d;
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

/// The tangent frame of protocol 6.2 step 1 at a unit normal n: x = e/|e| with
/// e = (1, 1, (-n_x - n_y)/(n_z + 1e-7)), y = (x cross n)/|x cross n|.
struct TangentFrame {
  Vector3 x;
  Vector3 y;
};
[[nodiscard]] inline TangentFrame tangent_frame(const Vector3& n) {
  const Vector3 e(1.0, 1.0, (-n.x() - n.y()) / (n.z() + 1e-7));  // the seed's 1e-7 (protocol 14.23)
  const Vector3 x = e.normalized();
  return {x, x.cross(n).normalized()};
}

/// Base position for the contact / approach priors (protocol 6.2, Eq. 1-2 of the paper):
/// P_w = c + s [cos(nu) n + sin(nu) (cos(xi) x - sin(xi) y)], so angle(P_w - c, n) = nu and
/// |P_w - c| = s (s = d + wrist_palm_offset).
[[nodiscard]] inline Vector3 contact_position(const Vector3& c, const Vector3& n, double nu, double standoff, double xi) {
  const TangentFrame t = tangent_frame(n);
  return c + standoff * (std::cos(nu) * n + std::sin(nu) * (std::cos(xi) * t.x - std::sin(xi) * t.y));
}

/// Orientation of protocol 6.3: q = q_align * F * R_roll(omega), q_align the shortest arc taking
/// (0, 0, -1) onto v = (P_w - c)/|P_w - c| (for v_x = v_y = 0 exactly, the axis is taken from
/// (0, -1, 0): identity for v = -z, pi about -x for v = +z, as the seed does).
[[nodiscard]] inline Matrix3 contact_orientation(const Vector3& v, const Matrix3& post_rotation, const Vector3& roll_axis,
                                                 double omega) {
  const Vector3 down(0.0, 0.0, -1.0);
  const double angle = std::acos(std::clamp(v.dot(down), -1.0, 1.0));
  Matrix3 align = Matrix3::Identity();
  if (v.x() == 0.0 && v.y() == 0.0) {
    if (angle != 0.0) align = Eigen::AngleAxisd(angle, Vector3(0.0, -1.0, 0.0).cross(v).normalized()).toRotationMatrix();
  } else {
    align = Eigen::AngleAxisd(angle, down.cross(v).normalized()).toRotationMatrix();
  }
  return align * post_rotation * Eigen::AngleAxisd(omega, roll_axis.normalized()).toRotationMatrix();
}

/// The full contact / approach pose (protocol 6.2 + 6.3).
[[nodiscard]] inline Isometry3 contact_pose(const Vector3& c, const Vector3& n, double nu, double standoff, double xi,
                                            double omega, const Matrix3& post_rotation, const Vector3& roll_axis) {
  QDGRASP_THROW_UNLESS(standoff > 0.0, "contact_pose: the standoff must be > 0, got ", standoff);
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = contact_position(c, n, nu, standoff, xi);
  pose.linear() = contact_orientation((pose.translation() - c).normalized(), post_rotation, roll_axis, omega);
  return pose;
}

/// Antipodal pose (protocol 6.5 step 5, Eq. 4): closing axis along a = (p_out - c)/|p_out - c|,
/// q = q_e * Rx(tau) * Rz(pi/2) with q_e the rotation taking e_x onto a (identity when a is
/// within 1e-7 of e_x); the base sits `wrist_to_axis` behind the midpoint along the local z.
[[nodiscard]] inline Isometry3 antipodal_pose(const Vector3& c, const Vector3& p_out, double tau, double wrist_to_axis) {
  const Vector3 span = p_out - c;
  QDGRASP_THROW_UNLESS(span.norm() > 0.0, "antipodal_pose: the two contacts coincide");
  const Vector3 a = span.normalized();
  const Vector3 ex = Vector3::UnitX();
  Matrix3 qe = Matrix3::Identity();
  const Vector3 axis = ex.cross(a);
  if (axis.norm() > 1e-7) qe = Eigen::AngleAxisd(std::acos(std::clamp(a.x(), -1.0, 1.0)), axis.normalized()).toRotationMatrix();
  Isometry3 pose = Isometry3::Identity();
  pose.linear() = qe * Eigen::AngleAxisd(tau, ex).toRotationMatrix() *
                  Eigen::AngleAxisd(std::acos(-1.0) / 2.0, Vector3::UnitZ()).toRotationMatrix();
  const Vector3 z = pose.linear().col(2);
  pose.translation() = c + 0.5 * span - wrist_to_axis * z;
  return pose;
}

}  // namespace qdgrasp::prior
