// Secondary exports (include/qdgrasp/io/export.hpp).
#include "qdgrasp/io/export.hpp"

#include <cmath>

#include <cstring>

#include "csv.hpp"
#include "qdgrasp/io/acronym.hpp"

namespace qdgrasp::io {

std::vector<ExportedGrasp> read_run_grasps(const std::filesystem::path& run_dir, const gripper::Gripper& gripper) {
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(run_dir / "grasps.csv"), run_dir.string(),
                       ": not a run folder (no grasps.csv)");
  std::vector<std::string> columns = {"id", "success", "fitness", "x", "y", "z", "qx", "qy", "qz", "qw"};
  std::vector<std::string> joints;
  for (const auto& j : gripper.hand.joints) {
    if (j.movable()) joints.push_back(j.name);
  }
  for (const auto& j : joints) columns.push_back("q_" + j);
  std::vector<ExportedGrasp> out;
  const std::filesystem::path file = run_dir / "grasps.csv";
  detail::read_csv(file, columns, [&](const std::vector<double>& v, std::size_t line) {
    // Ids are evaluation counters and fitness a number of shakes: anything else is not a run's.
    QDGRASP_THROW_UNLESS(v[0] >= 0.0 && v[0] < 9e15 && v[0] == std::floor(v[0]), file.string(), ":", line, ": id ", v[0],
                         " is not an evaluation id");
    QDGRASP_THROW_UNLESS(std::abs(v[2]) <= 1e6, file.string(), ":", line, ": fitness ", v[2], " is not a number of shakes");
    const Eigen::Vector4d q(v[6], v[7], v[8], v[9]);
    QDGRASP_THROW_UNLESS(std::isfinite(q.norm()) && q.norm() > 1e-9 && Eigen::Vector3d(v[3], v[4], v[5]).allFinite(),
                         file.string(), ":", line, ": the pose is not finite or its quaternion is zero");
    ExportedGrasp g;
    g.id = std::uint64_t(v[0]);
    g.success = v[1] > 0.5;
    g.fitness = int(std::lround(v[2]));
    g.pose.translation() = Eigen::Vector3d(v[3], v[4], v[5]);
    g.pose.linear() = Eigen::Quaterniond(v[9], v[6], v[7], v[8]).normalized().toRotationMatrix();
    g.joints.assign(v.begin() + 10, v.end());
    out.push_back(std::move(g));
  });
  return out;
}

void write_isaac_grasp(const std::filesystem::path& file, const std::vector<ExportedGrasp>& grasps,
                       const gripper::Gripper& gripper, const std::string& object_name) {
  std::vector<std::string> joints;
  for (const auto& j : gripper.hand.joints) {
    if (j.movable()) joints.push_back(j.name);
  }
  const Eigen::VectorXd open = gripper.open_configuration();
  const Eigen::Matrix3d to_export = export_rotation(gripper);
  std::ofstream out(file);
  QDGRASP_THROW_UNLESS(out.good(), file.string(), ": cannot write");
  out.precision(9);
  out << "format: isaac_grasp\nformat_version: 1.0\n";
  out << "object_frame: " << object_name << " (mesh-file frame)\n";
  out << "gripper_frame: \"" << export_frame_description(gripper) << "\"\n";
  out << "grasps:\n";
  for (const auto& g : grasps) {
    const Eigen::Quaterniond q(Eigen::Matrix3d(g.pose.linear() * to_export));
    const auto& t = g.pose.translation();
    out << "  grasp_" << g.id << ":\n";
    out << "    confidence: " << (g.success ? double(g.fitness) / 2.0 : 0.0) << "\n";
    out << "    position: [" << t.x() << ", " << t.y() << ", " << t.z() << "]\n";
    out << "    orientation: {w: " << q.w() << ", xyz: [" << q.x() << ", " << q.y() << ", " << q.z() << "]}\n";
    out << "    cspace_position:\n";
    for (std::size_t j = 0; j < joints.size(); ++j) out << "      " << joints[j] << ": " << g.joints[j] << "\n";
    out << "    pregrasp_cspace_position:\n";
    for (std::size_t j = 0; j < joints.size(); ++j) out << "      " << joints[j] << ": " << open[Eigen::Index(j)] << "\n";
  }
  QDGRASP_THROW_UNLESS(out.good(), file.string(), ": write failed");
}

void write_graspnet_npy(const std::filesystem::path& file, const std::vector<ExportedGrasp>& grasps,
                        const gripper::Gripper& gripper, int object_id) {
  const auto& d = gripper.description;
  QDGRASP_THROW_UNLESS(d.max_opening > 0.0, "export graspnet: ", d.name,
                       " is not a parallel-jaw gripper (graspnetAPI's GraspGroup describes two-finger grasps)");
  // graspnetAPI: x = approach, y = closing. From the ACRONYM frame (z = approach, x = closing).
  Eigen::Matrix3d acronym_to_graspnet;
  acronym_to_graspnet.col(0) = Eigen::Vector3d::UnitZ();
  acronym_to_graspnet.col(1) = Eigen::Vector3d::UnitX();
  acronym_to_graspnet.col(2) = Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d to_export = export_rotation(gripper) * acronym_to_graspnet;
  // Depth: from the base to the closing point along the approach axis.
  const double depth = d.tool_center_point.norm() > 0 ? d.tool_center_point.dot(d.approach_axis.normalized()) : 0.0;
  std::vector<double> data;
  for (const auto& g : grasps) {
    double width = 0.0;
    for (const double q : g.joints) width += q;  // two prismatic fingers: the opening after closing
    data.push_back(g.success ? double(g.fitness) / 2.0 : 0.0);
    data.push_back(width);
    data.push_back(0.02);  // graspnetAPI's default finger height
    data.push_back(depth);
    const Eigen::Matrix3d r = g.pose.linear() * to_export;
    for (int i = 0; i < 3; ++i) {
      for (int k = 0; k < 3; ++k) data.push_back(r(i, k));
    }
    const Eigen::Vector3d t = g.pose.translation() + g.pose.linear() * d.tool_center_point;
    data.insert(data.end(), {t.x(), t.y(), t.z(), double(object_id)});
  }
  // NumPy .npy version 1.0: magic, header length, a dict padded so the data starts 64-aligned.
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(grasps.size()) + ", 17), }";
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::ofstream out(file, std::ios::binary);
  QDGRASP_THROW_UNLESS(out.good(), file.string(), ": cannot write");
  out.write("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(header.size());
  const char le[2] = {char(len & 0xff), char(len >> 8)};
  out.write(le, 2);
  out.write(header.data(), std::streamsize(header.size()));
  out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size() * sizeof(double)));
  QDGRASP_THROW_UNLESS(out.good(), file.string(), ": write failed");
}

}  // namespace qdgrasp::io
