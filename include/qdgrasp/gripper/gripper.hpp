// qdgrasp/gripper/gripper.hpp: a gripper = its hand model (URDF) + its description file (YAML),
// which states what a URDF cannot (docs/grippers.md explains every field):
//   base_link          the frame a prior places (the seed's virtual joints are not the hand);
//   approach_axis      base-frame axis that points at the object (+z panda, +x allegro, -y shadow);
//   roll_axis          the axis of the roll angle omega, and post_rotation, the fixed rotation F
//                      of protocol 6.3 (q = q_align * F * R_roll(omega));
//   finger_links       links whose contact with the object counts as touching;
//   actuated_joints    with their OPEN and CLOSED values (explicit: several URDFs write the
//                      closed value in `lower`), motor force and maximum velocity;
//   initial_joints     start values other than `open` (e.g. Allegro's thumb opposition 1.396);
//   synergies          named sets of actuated joints closed together;
//   gene_joints        joints whose start value comes from genes (Barrett spread), with the
//                      range a gene in [-1, 1] is projected onto;
//   wrist_palm_offset, standoff [d_min, d_max], max_opening, tool_center_point, base_hold_force.
// Immutable after loading; share it between threads by const reference.
#pragma once

#include <string>
#include <vector>

#include "qdgrasp/gripper/hand_model.hpp"

namespace qdgrasp::gripper {

struct ActuatedJoint {
  std::string name;
  double open = 0.0;
  double closed = 0.0;
  double force = 0.0;     // N or N m
  double velocity = 0.0;  // maximum joint velocity
  int q_index = -1;       // resolved against the hand model
};

struct InitialJoint {
  std::string name;
  double value = 0.0;
  int q_index = -1;
};

struct Synergy {
  std::string name;
  std::vector<std::string> joints;  // names of actuated joints
  std::vector<int> actuated;        // indices into actuated_joints
};

struct GeneJoint {
  std::string name;
  double from = 0.0;  // value for gene -1
  double to = 0.0;    // value for gene +1 (projection a + (g + 1)/2 (b - a), protocol 5)
  int q_index = -1;
};

struct GripperDescription {
  std::string name;
  std::string urdf;  // as written in the file
  std::string urdf_source;  // where users get that URDF (named in the error when it is missing)
  std::string base_link;
  Vector3 approach_axis = Vector3::UnitZ();
  Vector3 roll_axis = Vector3::UnitZ();
  Eigen::Matrix3d post_rotation = Eigen::Matrix3d::Identity();
  std::vector<std::string> finger_links;
  std::vector<ActuatedJoint> actuated_joints;
  std::vector<InitialJoint> initial_joints;
  std::vector<Synergy> synergies;
  std::vector<GeneJoint> gene_joints;
  double wrist_palm_offset = 0.0;
  double standoff_min = 0.0;
  double standoff_max = 0.0;
  double max_opening = 0.0;  // 0 = not a parallel gripper
  Vector3 tool_center_point = Vector3::Zero();  // in the base frame
  double base_hold_force = 100.0;               // force holding the base joints (protocol 7)
};

class Gripper {
 public:
  GripperDescription description;
  HandModel hand;
  std::string description_file;
  std::vector<int> finger_link_indices;  // into hand.links
  /// Box of the collision shapes with the base at the origin and the fingers open (the
  /// gripper's contribution to the search cube, protocol 4.1), computed at load.
  geometry::Aabb open_bounds;

  /// q with every actuated joint open, then initial_joints applied (gene joints at 0).
  [[nodiscard]] Eigen::VectorXd open_configuration() const;
  /// Index of a synergy by name (throws listing the names).
  [[nodiscard]] int synergy_index(const std::string& name) const;
  /// Number of genes a prior appends for the closing strategy: 1 synergy gene when the hand has
  /// more than one synergy, plus one gene per gene joint (protocol 5).
  [[nodiscard]] std::size_t closing_genes() const noexcept {
    return (description.synergies.size() > 1 ? 1 : 0) + description.gene_joints.size();
  }
};

struct GripperLoadOptions {
  /// Folder against which a relative `urdf:` path is resolved when it is not found next to the
  /// description file (e.g. ../shared/assets for the shipped presets).
  std::string assets_dir;
  bool load_visual = true;
};

/// Loads a description file and its URDF; checks that every named link and joint exists below
/// the base link, that actuated joints are movable, that synergies are non-empty and name
/// actuated joints, and that ranges are ordered. Errors name the file, the field and the value.
[[nodiscard]] Gripper load_gripper(const std::string& description_file, const GripperLoadOptions& options = {});

/// The folder holding the shipped description presets (panda_2f, robotiq_2f, bh280, allegro,
/// shadow, builtin_parallel) in the source tree or the installed share/ folder.
[[nodiscard]] std::string preset_directory();

/// Loads a preset by name ("panda_2f", ...), or "builtin:parallel" for the shipped primitive
/// parallel-jaw gripper, which needs no assets.
[[nodiscard]] Gripper load_gripper_preset(const std::string& name, const GripperLoadOptions& options = {});

}  // namespace qdgrasp::gripper
