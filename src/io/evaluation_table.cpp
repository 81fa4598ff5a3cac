// Batch evaluation tables (include/qdgrasp/io/evaluation_table.hpp).
#include "qdgrasp/io/evaluation_table.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "csv.hpp"

namespace qdgrasp::io {

using geometry::Vector3;

namespace {

constexpr const char* kPoseColumns[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};

std::string gene_column(std::size_t g) {
  std::string name = "g";
  name += std::to_string(g);
  return name;
}

std::string row_id(const detail::CsvTable& t, std::size_t row) {
  if (const auto c = t.find("id")) return t.rows[row][*c];
  return std::to_string(row);
}

/// A number cell, or empty for NaN (a diagnostic the prior does not set).
void cell(std::ostream& out, double v) {
  out << ',';
  if (std::isfinite(v)) out << v;
}

void cells(std::ostream& out, const Vector3& v) {
  for (int k = 0; k < 3; ++k) cell(out, v[k]);
}

}  // namespace

std::string init_column(const std::string& joint_name) {
  constexpr std::string_view suffix = "_joint";
  std::string base = joint_name;
  if (base.size() > suffix.size() && base.compare(base.size() - suffix.size(), suffix.size(), suffix) == 0) {
    base.resize(base.size() - suffix.size());
  }
  return base + "_init";
}

std::string mount_axis(int mount_joint) {
  static const char* const names[] = {"x", "y", "z", "rx", "ry", "rz"};
  QDGRASP_THROW_UNLESS(mount_joint >= 0 && mount_joint < 6, "mount joint ", mount_joint, " is not in [0, 5]");
  return names[mount_joint];
}

std::vector<EvaluationInput> read_pose_table(const std::filesystem::path& file, const gripper::Gripper& hand,
                                             const geometry::ObjectModel& object, geometry::Frame frame,
                                             bool skip_unmapped) {
  const detail::CsvTable t = detail::read_table(file);
  std::vector<std::size_t> pose;
  for (const char* c : kPoseColumns) pose.push_back(t.require(c, "the hand base pose"));
  const auto& d = hand.description;
  std::optional<std::size_t> synergy;
  if (d.synergies.size() > 1) {
    synergy = t.require("synergy", d.name + " has " + std::to_string(d.synergies.size()) + " synergies");
  }
  std::vector<std::size_t> init;
  for (std::size_t k = 0; k < d.gene_joints.size(); ++k) {
    const std::string name = init_column(d.gene_joints[k].name);
    auto c = t.find(name);
    if (!c) c = t.find("init" + std::to_string(k + 1));  // the oracle's aliases
    QDGRASP_THROW_UNLESS(c.has_value(), file.string(), ": no column '", name, "' (start value of gene joint '",
                         d.gene_joints[k].name, "' of ", d.name, ") in the header '", t.header_line, "'");
    init.push_back(*c);
  }
  std::vector<EvaluationInput> out;
  out.reserve(t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (skip_unmapped && std::all_of(pose.begin(), pose.end(), [&](std::size_t c) { return t.rows[r][c].empty(); })) {
      continue;
    }
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = t.number(r, pose[std::size_t(k)]);
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    QDGRASP_THROW_UNLESS(std::abs(q.norm() - 1.0) < 1e-6, file.string(), ":", t.lines[r], ": quaternion (", v[3], ", ",
                         v[4], ", ", v[5], ", ", v[6], ") is not unit length (norm ", q.norm(), ")");
    prior::Grasp g;
    g.base_pose.linear() = q.normalized().toRotationMatrix();
    g.base_pose.translation() = Vector3(v[0], v[1], v[2]);
    g.base_pose = object.convert(g.base_pose, frame, geometry::Frame::Com);
    if (synergy) {
      const double s = t.number(r, *synergy);
      QDGRASP_THROW_UNLESS(s == std::floor(s) && s >= 0 && s < double(d.synergies.size()), file.string(), ":",
                           t.lines[r], ": column 'synergy' must be an integer in [0, ", d.synergies.size() - 1, "], got ", s);
      g.synergy = int(s);
    }
    for (std::size_t k = 0; k < init.size(); ++k) g.initial_joints.push_back({d.gene_joints[k].q_index, t.number(r, init[k])});
    out.push_back({row_id(t, r), Eigen::VectorXd(), g});
  }
  return out;
}

std::vector<EvaluationInput> read_genome_table(const std::filesystem::path& file, std::size_t genes) {
  const detail::CsvTable t = detail::read_table(file);
  std::vector<std::size_t> columns;
  for (std::size_t g = 0; g < genes; ++g) {
    columns.push_back(t.require(gene_column(g), "the genome has " + std::to_string(genes) + " genes"));
  }
  QDGRASP_THROW_UNLESS(!t.find(gene_column(genes)), file.string(), ": column 'g", genes,
                       "' found, but the genome has ", genes, " genes (g0..g", genes - 1, ")");
  std::vector<EvaluationInput> out;
  out.reserve(t.rows.size());
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    Eigen::VectorXd genome(static_cast<Eigen::Index>(genes));
    for (std::size_t g = 0; g < genes; ++g) {
      genome[Eigen::Index(g)] = t.number(r, columns[g]);
      QDGRASP_THROW_UNLESS(genome[Eigen::Index(g)] >= -1.0 && genome[Eigen::Index(g)] <= 1.0, file.string(), ":",
                           t.lines[r], ": column 'g", g, "' must be in [-1, 1], got ", genome[Eigen::Index(g)]);
    }
    out.push_back({row_id(t, r), std::move(genome), prior::Invalid{"not mapped"}});
  }
  return out;
}

EvaluationTableWriter::EvaluationTableWriter(const std::filesystem::path& file, const gripper::Gripper& hand,
                                             const geometry::ObjectModel& object, geometry::Frame frame,
                                             std::vector<eval::ShakeSpec> shakes, Eigen::Index genes)
    : file_(file), out_(file), hand_(hand), object_(object), frame_(frame), shakes_(std::move(shakes)), genes_(genes) {
  std::ostream& header = out_.stream();
  header.precision(std::numeric_limits<double>::max_digits10);
  const auto& d = hand_.description;
  header << "id";
  for (Eigen::Index g = 0; g < genes_; ++g) header << ",g" << g;
  for (const char* c : kPoseColumns) header << ',' << c;
  if (d.synergies.size() > 1) header << ",synergy";
  for (const auto& j : d.gene_joints) header << ',' << init_column(j.name);
  header << ",is_valid,invalid_reason,touched,is_success,is_robust,fitness";
  for (const auto& s : shakes_) header << ",shake_" << mount_axis(s.mount_joint) << "_ok,shake_" << mount_axis(s.mount_joint) << "_blocks";
  header << ",status,steps";
  for (const auto& j : hand_.hand.joints) {
    if (j.movable()) header << ",q_" << j.name;
  }
  header << ",cpf_x,cpf_y,cpf_z,contact_x,contact_y,contact_z,normal_x,normal_y,normal_z,prior_nu,prior_d,prior_ksi,"
          "prior_omega,prior_tau,seconds\n";
  out_.commit();
}

void EvaluationTableWriter::append(const EvaluationInput& in, const eval::EvaluationResult& r) {
  QDGRASP_THROW_UNLESS(in.genome.size() == genes_, file_.string(), ": row '", in.id, "' has ", in.genome.size(),
                       " genes, the table ", genes_);
  const auto& d = hand_.description;
  std::ostream& out = out_.stream();
  const prior::Grasp* g = std::get_if<prior::Grasp>(&in.grasp);
  out << in.id;
  for (Eigen::Index k = 0; k < in.genome.size(); ++k) out << ',' << in.genome[k];
  if (g != nullptr) {
    const geometry::Isometry3 p = object_.convert(g->base_pose, geometry::Frame::Com, frame_);
    const Eigen::Quaterniond q(p.rotation());
    cells(out, p.translation());
    for (double c : {q.x(), q.y(), q.z(), q.w()}) cell(out, c);
  } else {
    out << ",,,,,,,";
  }
  if (d.synergies.size() > 1) out << ',' << (g != nullptr ? std::to_string(g->synergy) : "");
  for (const auto& j : d.gene_joints) {
    out << ',';
    if (g == nullptr) continue;
    for (const auto& v : g->initial_joints) {
      if (v.q_index == j.q_index) out << v.value;
    }
  }
  const char* reason = r.status == eval::Status::Overlap          ? "overlap"
                       : r.status == eval::Status::InvalidPose    ? "mapping_failed"
                       : r.status == eval::Status::PhysicsFailure ? "error: physics failure"
                                                                  : "";
  out << ',' << int(r.is_valid) << ',' << reason << ',' << int(r.touched) << ',' << int(r.success) << ','
      << int(r.robust()) << ',' << r.fitness;
  for (std::size_t s = 0; s < shakes_.size(); ++s) {
    if (s < r.shakes.size()) {
      const auto& sh = r.shakes[s];
      const int blocks = sh.survived ? sh.targets_done : sh.targets_done - 1;
      out << ',' << int(sh.survived) << ',' << blocks;
    } else {
      out << ",,";
    }
  }
  out << ',' << eval::to_string(r.status) << ',' << r.steps;
  for (Eigen::Index k = 0; k < Eigen::Index(hand_.hand.dof()); ++k) {
    out << ',';
    if (r.status == eval::Status::NoContact || r.status == eval::Status::Grasped) out << r.joints_after[k];
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const bool antipodal = g != nullptr && g->second_contact.has_value();
  if (g != nullptr) {
    cells(out, g->finder_point);
    cells(out, g->contact);
    cells(out, g->normal);
    cell(out, antipodal ? nan : g->nu);
    cell(out, g->d);
    cell(out, g->xi);
    cell(out, antipodal ? nan : g->omega);
    cell(out, antipodal ? g->omega : nan);
  } else {
    out << ",,,,,,,,,,,,,,";
  }
  cell(out, r.time.total);
  out << '\n';
}

void EvaluationTableWriter::flush() {
  out_.commit();
}

void write_evaluation_table(const std::filesystem::path& file, const std::vector<EvaluationInput>& inputs,
                            const std::vector<eval::EvaluationResult>& results, const gripper::Gripper& hand,
                            const geometry::ObjectModel& object, geometry::Frame frame,
                            const std::vector<eval::ShakeSpec>& shakes) {
  QDGRASP_THROW_UNLESS(inputs.size() == results.size(), "write_evaluation_table: ", inputs.size(), " inputs but ",
                       results.size(), " results");
  const Eigen::Index genes = inputs.empty() ? 0 : inputs.front().genome.size();
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    EvaluationTableWriter writer(tmp, hand, object, frame, shakes, genes);
    for (std::size_t i = 0; i < inputs.size(); ++i) writer.append(inputs[i], results[i]);
    writer.flush();
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace qdgrasp::io
