// Gripper description files (YAML, yaml-cpp) and presets (see include/qdgrasp/gripper/gripper.hpp
// and docs/grippers.md).
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::gripper {

namespace fs = std::filesystem;

namespace {

/// Reads fields of one YAML map, naming the file and the field in every error, and refusing
/// keys it does not know (a typo must not silently fall back to a default).
class Fields {
 public:
  Fields(const YAML::Node& node, std::string file, std::string where)
      : node_(node), file_(std::move(file)), where_(std::move(where)) {
    QDGRASP_THROW_UNLESS(node_.IsMap(), file_, ": ", where_, " must be a map");
  }

  [[nodiscard]] bool has(const std::string& key) {
    known_.insert(key);
    return static_cast<bool>(node_[key]);
  }
  [[nodiscard]] YAML::Node get(const std::string& key) {
    QDGRASP_THROW_UNLESS(has(key), file_, ": ", where_, " lacks the field '", key, "'");
    return node_[key];
  }
  template <typename T>
  T as(const std::string& key) {
    const YAML::Node value = get(key);
    try {
      return value.as<T>();
    } catch (const YAML::Exception&) {
      throw Error(file_ + ": " + where_ + " field '" + key + "' has an invalid value '" + YAML::Dump(value) + "'");
    }
  }
  template <typename T>
  T as(const std::string& key, T fallback) {
    return has(key) ? as<T>(key) : fallback;
  }
  double number(const std::string& key) {
    const auto v = as<double>(key);
    QDGRASP_THROW_UNLESS(std::isfinite(v), file_, ": ", where_, " field '", key, "' must be finite, got ", v);
    return v;
  }
  Vector3 vector3(const std::string& key) {
    const auto v = as<std::vector<double>>(key);
    QDGRASP_THROW_UNLESS(v.size() == 3, file_, ": ", where_, " field '", key, "' needs 3 numbers, got ", v.size());
    return {v[0], v[1], v[2]};
  }
  void finish() const {
    std::set<std::string> seen;  // yaml-cpp keeps a repeated key and answers with its first value
    for (const auto& entry : node_) {
      QDGRASP_THROW_UNLESS(entry.first.IsScalar(), file_, ": ", where_, " has a field that is not a plain name: '",
                           YAML::Dump(entry.first), "'");
      const std::string key = entry.first.Scalar();
      QDGRASP_THROW_UNLESS(known_.count(key) != 0, file_, ": ", where_, " has an unknown field '", key, "'");
      QDGRASP_THROW_UNLESS(seen.insert(key).second, file_, ": ", where_, " gives the field '", key, "' twice");
    }
  }
  [[nodiscard]] const std::string& file() const { return file_; }

 private:
  YAML::Node node_;
  std::string file_;
  std::string where_;
  std::set<std::string> known_;
};

Vector3 unit(const Vector3& v, const std::string& file, const std::string& field) {
  QDGRASP_THROW_UNLESS(v.norm() > 0.0, file, ": field '", field, "' must be a non-zero vector");
  return v.normalized();
}

GripperDescription parse(const YAML::Node& root, const std::string& file) {
  Fields f(root, file, "the description");
  GripperDescription d;
  d.name = f.as<std::string>("name");
  d.urdf = f.as<std::string>("urdf");
  if (f.has("urdf_source")) d.urdf_source = f.as<std::string>("urdf_source");
  d.base_link = f.as<std::string>("base_link");
  d.approach_axis = unit(f.vector3("approach_axis"), file, "approach_axis");
  d.roll_axis = unit(f.vector3("roll_axis"), file, "roll_axis");
  if (f.has("post_rotation")) {
    const YAML::Node list = f.get("post_rotation");
    QDGRASP_THROW_UNLESS(list.IsSequence(), file, ": field 'post_rotation' must be a list of {axis, angle}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      Fields r(list[i], file, "post_rotation[" + std::to_string(i) + "]");
      const Vector3 axis = unit(r.vector3("axis"), file, "post_rotation axis");
      d.post_rotation = d.post_rotation * Eigen::AngleAxisd(r.number("angle"), axis).toRotationMatrix();
      r.finish();
    }
  }
  d.finger_links = f.as<std::vector<std::string>>("finger_links");
  const YAML::Node actuated = f.get("actuated_joints");
  QDGRASP_THROW_UNLESS(actuated.IsSequence() && actuated.size() > 0, file,
                       ": field 'actuated_joints' must be a non-empty list");
  for (std::size_t i = 0; i < actuated.size(); ++i) {
    Fields a(actuated[i], file, "actuated_joints[" + std::to_string(i) + "]");
    ActuatedJoint joint;
    joint.name = a.as<std::string>("name");
    joint.open = a.number("open");
    joint.closed = a.number("closed");
    // Force and velocity default to the URDF's effort and velocity (resolved later).
    joint.force = a.has("force") ? a.number("force") : -1.0;
    joint.velocity = a.has("velocity") ? a.number("velocity") : -1.0;
    a.finish();
    d.actuated_joints.push_back(joint);
  }
  if (f.has("initial_joints")) {
    for (const auto& entry : f.get("initial_joints")) {
      d.initial_joints.push_back({entry.first.as<std::string>(), entry.second.as<double>(), -1});
    }
  }
  const YAML::Node synergies = f.get("synergies");
  QDGRASP_THROW_UNLESS(synergies.IsSequence() && synergies.size() > 0, file,
                       ": field 'synergies' must be a non-empty list");
  for (std::size_t i = 0; i < synergies.size(); ++i) {
    Fields s(synergies[i], file, "synergies[" + std::to_string(i) + "]");
    Synergy synergy;
    synergy.name = s.as<std::string>("name");
    synergy.joints = s.as<std::vector<std::string>>("joints");
    QDGRASP_THROW_UNLESS(!synergy.joints.empty(), file, ": synergy '", synergy.name, "' has no joints");
    s.finish();
    d.synergies.push_back(synergy);
  }
  if (f.has("gene_joints")) {
    const YAML::Node genes = f.get("gene_joints");
    for (std::size_t i = 0; i < genes.size(); ++i) {
      Fields g(genes[i], file, "gene_joints[" + std::to_string(i) + "]");
      GeneJoint joint;
      joint.name = g.as<std::string>("name");
      const auto range = g.as<std::vector<double>>("range");
      QDGRASP_THROW_UNLESS(range.size() == 2, file, ": gene joint '", joint.name, "' range needs 2 numbers");
      joint.from = range[0];
      joint.to = range[1];
      g.finish();
      d.gene_joints.push_back(joint);
    }
  }
  d.wrist_palm_offset = f.number("wrist_palm_offset");
  const auto standoff = f.as<std::vector<double>>("standoff");
  QDGRASP_THROW_UNLESS(standoff.size() == 2 && standoff[0] >= 0.0 && standoff[0] <= standoff[1], file,
                       ": field 'standoff' must be [d_min, d_max] with 0 <= d_min <= d_max");
  d.standoff_min = standoff[0];
  d.standoff_max = standoff[1];
  d.max_opening = f.has("max_opening") ? f.number("max_opening") : 0.0;
  QDGRASP_THROW_UNLESS(d.max_opening >= 0.0, file, ": field 'max_opening' must be >= 0, got ", d.max_opening);
  d.tool_center_point = f.has("tool_center_point") ? f.vector3("tool_center_point") : Vector3::Zero();
  d.base_hold_force = f.has("base_hold_force") ? f.number("base_hold_force") : 100.0;
  QDGRASP_THROW_UNLESS(d.base_hold_force > 0.0, file, ": field 'base_hold_force' must be > 0, got ", d.base_hold_force);
  f.finish();
  return d;
}

fs::path resolve_urdf(const GripperDescription& d, const fs::path& description_file, const std::string& assets_dir) {
  const fs::path relative(d.urdf);
  if (relative.is_absolute()) return relative;
  const fs::path beside = description_file.parent_path() / relative;
  if (fs::exists(beside)) return beside;
  if (!assets_dir.empty() && fs::exists(fs::path(assets_dir) / relative)) return fs::path(assets_dir) / relative;
  // The shipped presets reference URDFs the repository does not carry: say where the file is
  // expected and where it comes from, so that a user can fetch it.
  const std::string point_at = "set QDGRASP_ASSETS or pass --assets to a folder holding " + d.urdf;
  std::string advice;
  if (assets_dir.empty()) {
    advice = " (no assets folder given: " + point_at + ")";
  } else if (!fs::is_directory(assets_dir)) {
    advice = " and the assets folder '" + assets_dir + "' does not exist (" + point_at + ")";
  } else {
    advice = " nor under the assets folder '" + assets_dir + "' (expected " + (fs::path(assets_dir) / relative).string() + ")";
  }
  if (!d.urdf_source.empty()) advice += "; the URDF and its meshes come from " + d.urdf_source;
  // load_gripper prefixes the description file's name.
  throw Error("urdf '" + d.urdf + "' not found next to the description" + advice);
}

}  // namespace

Eigen::VectorXd Gripper::open_configuration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(hand.dof()));
  for (const auto& joint : description.actuated_joints) q[joint.q_index] = joint.open;
  for (const auto& joint : description.initial_joints) q[joint.q_index] = joint.value;
  return q;
}

int Gripper::synergy_index(const std::string& name) const {
  std::string known;
  for (std::size_t i = 0; i < description.synergies.size(); ++i) {
    if (description.synergies[i].name == name) return static_cast<int>(i);
    known += (i ? ", " : "") + description.synergies[i].name;
  }
  throw Error(description_file + ": no synergy named '" + name + "' (known: " + known + ")");
}

Gripper load_gripper(const std::string& description_path, const GripperLoadOptions& options) {
  const fs::path file(description_path);
  std::error_code ec;  // a path the system refuses (too long, ...) is a bad input, not a crash
  QDGRASP_THROW_UNLESS(fs::is_regular_file(file, ec), file.string(), ": gripper description not found",
                       ec ? " (" + ec.message() + ")" : std::string());
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw Error(file.string() + ": YAML parse error: " + e.what());
  }
  Gripper gripper;
  gripper.description_file = file.string();
  gripper.description = parse(root, file.string());
  GripperDescription& d = gripper.description;
  HandLoadOptions hand_options;
  hand_options.base_link = d.base_link;
  hand_options.load_visual = options.load_visual;
  try {
    gripper.hand = load_hand_urdf(resolve_urdf(d, file, options.assets_dir).string(), hand_options);
  } catch (const Error& e) {
    throw Error(file.string() + ": " + e.what());  // say which description led there
  }
  const HandModel& hand = gripper.hand;
  const std::string& where = gripper.description_file;

  for (const auto& link : d.finger_links) {
    const int index = hand.link_index(link);
    QDGRASP_THROW_UNLESS(index >= 0, where, ": finger_links names '", link, "', which is not a link below base_link '",
                         d.base_link, "' of ", hand.source);
    gripper.finger_link_indices.push_back(index);
  }
  const auto movable_joint = [&](const std::string& name, const char* field) {
    const int j = hand.joint_index(name);
    QDGRASP_THROW_UNLESS(j >= 0, where, ": ", field, " names the joint '", name, "', which ", hand.source,
                         " lacks below base_link '", d.base_link, "'");
    QDGRASP_THROW_UNLESS(hand.joints[static_cast<std::size_t>(j)].movable(), where, ": ", field, " names '", name,
                         "', a fixed joint");
    return j;
  };
  for (auto& joint : d.actuated_joints) {
    const int j = movable_joint(joint.name, "actuated_joints");
    const Joint& urdf_joint = hand.joints[static_cast<std::size_t>(j)];
    joint.q_index = urdf_joint.q_index;
    if (joint.force < 0.0) joint.force = urdf_joint.effort;
    if (joint.velocity < 0.0) joint.velocity = urdf_joint.velocity;
    QDGRASP_THROW_UNLESS(joint.force > 0.0 && joint.velocity > 0.0, where, ": actuated joint '", joint.name,
                         "' needs force and velocity > 0, got ", joint.force, " and ", joint.velocity);
  }
  for (auto& joint : d.initial_joints) joint.q_index = hand.joints[static_cast<std::size_t>(movable_joint(joint.name, "initial_joints"))].q_index;
  for (auto& joint : d.gene_joints) joint.q_index = hand.joints[static_cast<std::size_t>(movable_joint(joint.name, "gene_joints"))].q_index;
  for (auto& synergy : d.synergies) {
    for (const auto& name : synergy.joints) {
      int found = -1;
      for (std::size_t a = 0; a < d.actuated_joints.size(); ++a) {
        if (d.actuated_joints[a].name == name) found = static_cast<int>(a);
      }
      QDGRASP_THROW_UNLESS(found >= 0, where, ": synergy '", synergy.name, "' names '", name,
                           "', which is not one of the actuated_joints");
      synergy.actuated.push_back(found);
    }
  }
  gripper.open_bounds = gripper.hand.collision_bounds(Isometry3::Identity(), gripper.open_configuration());
  return gripper;
}

std::string preset_directory() {
  if (const char* env = std::getenv("QDGRASP_DATA_DIR"); env != nullptr && *env != '\0') {
    return (fs::path(env) / "grippers").string();
  }
  // The source tree when this library was built from one that still exists, else the installed
  // share/ folder.
  if (fs::is_directory(QDGRASP_SOURCE_DATA_DIR "/grippers")) return QDGRASP_SOURCE_DATA_DIR "/grippers";
  return QDGRASP_INSTALL_DATA_DIR "/grippers";
}

Gripper load_gripper_preset(const std::string& name, const GripperLoadOptions& options) {
  const std::string file_name = name == "builtin:parallel" ? "builtin_parallel/builtin_parallel" : name;
  const fs::path file = fs::path(preset_directory()) / (file_name + ".yaml");
  QDGRASP_THROW_UNLESS(fs::is_regular_file(file), "gripper preset '", name, "': no file ", file.string(),
                       " (presets: panda_2f, robotiq_2f, bh280, allegro, shadow, builtin:parallel)");
  return load_gripper(file.string(), options);
}

}  // namespace qdgrasp::gripper
