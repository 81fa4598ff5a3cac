// The golden poses of protocol 6.3 (all five hands) and 6.5 (antipodal), to 1e-6.
#include <catch2/catch.hpp>

#include <numbers>

#include "qdgrasp/prior/pose_formulas.hpp"

using namespace qdgrasp::prior;

namespace {
constexpr double kPi = std::numbers::pi;
Matrix3 rot(const Vector3& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

/// Same rotation as the quaternion (x, y, z, w), up to sign.
bool same_rotation(const Matrix3& r, double x, double y, double z, double w) {
  const Eigen::Quaterniond q(r);
  const Eigen::Quaterniond g(w, x, y, z);
  return std::abs(std::abs(q.dot(g)) - 1.0) < 1e-6;
}

struct Golden {
  const char* hand;
  double standoff;
  Matrix3 post_rotation;
  Vector3 roll_axis;
  Vector3 position;
  double qx, qy, qz, qw;
};
}  // namespace

TEST_CASE("Contact / approach poses reproduce protocol 6.3's golden values", "[prior][golden]") {
  const Vector3 c(0.01, -0.02, 0.03);
  const Vector3 n = Vector3(0.3, -0.5, 0.8).normalized();
  const double nu = 0.3, xi = 1.1, omega = 0.7;
  const Golden golden[] = {
      {"panda_2f", 0.086, rot(Vector3::UnitZ(), -kPi / 2), Vector3::UnitZ(), {0.028188, -0.041919, 0.111146},
       -0.422339, -0.890736, -0.070851, 0.152312},
      {"robotiq_2f", 0.108, Matrix3::Identity(), Vector3::UnitZ(), {0.032841, -0.047526, 0.131905},
       -0.928484, -0.331207, 0.057602, 0.157800},
      {"bh280", 0.095, rot(Vector3::UnitZ(), -kPi / 2), Vector3::UnitZ(), {0.030092, -0.044213, 0.119638},
       -0.422339, -0.890736, -0.070851, 0.152312},
      {"allegro", 0.02, rot(Vector3::UnitY(), kPi / 2) * rot(Vector3::UnitY(), kPi), Vector3::UnitX(),
       {0.014230, -0.025097, 0.048871}, 0.615807, 0.345781, -0.697268, 0.122617},
      {"shadow", 0.02, rot(Vector3::UnitY(), -kPi / 2) * rot(Vector3::UnitZ(), kPi / 2), Vector3::UnitY(),
       {0.014230, -0.025097, 0.048871}, -0.781822, -0.227446, -0.127247, -0.566420},
  };
  for (const auto& g : golden) {
    INFO(g.hand);
    const Isometry3 pose = contact_pose(c, n, nu, g.standoff, xi, omega, g.post_rotation, g.roll_axis);
    CHECK((pose.translation() - g.position).cwiseAbs().maxCoeff() < 1e-6);
    CHECK(same_rotation(pose.linear(), g.qx, g.qy, g.qz, g.qw));
    // nu is the angle between (P_w - c) and n; the standoff is the distance.
    const Vector3 v = pose.translation() - c;
    CHECK(std::acos(v.normalized().dot(n)) == Approx(nu).margin(1e-12));
    CHECK(v.norm() == Approx(g.standoff).margin(1e-12));
  }
  // panda, n = +z, nu = d = xi = omega = 0 (the v_x = v_y = 0 special case).
  const Isometry3 up = contact_pose(c, Vector3::UnitZ(), 0.0, 0.066, 0.0, 0.0, rot(Vector3::UnitZ(), -kPi / 2),
                                    Vector3::UnitZ());
  CHECK((up.translation() - Vector3(0.01, -0.02, 0.096)).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(same_rotation(up.linear(), -0.707107, -0.707107, 0.0, 0.0));
}

TEST_CASE("The hand's approach axis points at the contact point", "[prior][golden]") {
  // Panda/robotiq/bh280 approach along local +z, allegro +x, shadow -y (protocol 6.3).
  const Vector3 c(0.0, 0.01, 0.02);
  const Vector3 n = Vector3(-0.2, 0.9, 0.1).normalized();
  struct Hand {
    Matrix3 f;
    Vector3 roll;
    Vector3 approach;
  };
  const Hand hands[] = {{rot(Vector3::UnitZ(), -kPi / 2), Vector3::UnitZ(), Vector3::UnitZ()},
                        {Matrix3::Identity(), Vector3::UnitZ(), Vector3::UnitZ()},
                        {rot(Vector3::UnitY(), kPi / 2) * rot(Vector3::UnitY(), kPi), Vector3::UnitX(), Vector3::UnitX()},
                        {rot(Vector3::UnitY(), -kPi / 2) * rot(Vector3::UnitZ(), kPi / 2), Vector3::UnitY(), -Vector3::UnitY()}};
  for (const auto& h : hands) {
    for (double nu : {0.0, 0.4, 1.2}) {
      const Isometry3 pose = contact_pose(c, n, nu, 0.1, 2.0, 0.5, h.f, h.roll);
      const Vector3 towards_c = (c - pose.translation()).normalized();
      REQUIRE((pose.linear() * h.approach - towards_c).norm() < 1e-12);
    }
  }
}

TEST_CASE("Antipodal poses reproduce protocol 6.5's golden values", "[prior][golden]") {
  const Vector3 p_in(0.02, 0.0, 0.05), p_out(-0.03, 0.01, 0.04);
  const Isometry3 tau0 = antipodal_pose(p_in, p_out, 0.0, 0.112);
  CHECK((tau0.translation() - Vector3(-0.026554, -0.104886, 0.042886)).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(same_rotation(tau0.linear(), 0.495259, 0.495259, 0.592405, -0.398113));
  const Isometry3 tau1 = antipodal_pose(p_in, p_out, 1.0, 0.112);
  CHECK((tau1.translation() - Vector3(-0.034783, -0.052593, 0.136324)).cwiseAbs().maxCoeff() < 1e-6);
  CHECK(same_rotation(tau1.linear(), 0.718645, 0.625496, 0.282445, -0.111937));
  // The local y axis is the closing axis: -a (protocol 6.5).
  const Vector3 a = (p_out - p_in).normalized();
  CHECK((tau1.linear().col(1) + a).norm() < 1e-12);
  CHECK_THROWS_AS(antipodal_pose(p_in, p_in, 0.0, 0.112), qdgrasp::InvalidArgument);
}
