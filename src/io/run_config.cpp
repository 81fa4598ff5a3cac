// Run configuration files (include/qdgrasp/io/run_config.hpp).
//
// One table of keys (visit_fields) drives reading, writing and the unknown-key check, so a new
// parameter is added in one place.
#include "qdgrasp/io/run_config.hpp"

#include <algorithm>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include <set>

#include "qdgrasp/io/coverage.hpp"
#include "qdgrasp/io/seed_scene.hpp"
#include "qdgrasp/version.hpp"

namespace qdgrasp::io {

using geometry::Vector3;

namespace {

using Path = std::vector<std::string>;

std::string dotted(const Path& path) {
  std::string out;
  for (const auto& p : path) out += (out.empty() ? "" : ".") + p;
  return out;
}

/// Calls f(path, field) for every scalar field of a configuration.
template <typename Config, typename F>
void visit_fields(Config& c, F&& f) {
  f(Path{"hand"}, c.hand);
  f(Path{"object"}, c.object);
  f(Path{"object_mass"}, c.object_mass);
  f(Path{"object_scale"}, c.object_scale);
  f(Path{"object_density"}, c.object_density);
  f(Path{"assets"}, c.assets);
  f(Path{"reference"}, c.reference);
  f(Path{"reference_frame"}, c.reference_frame);
  f(Path{"finder_box"}, c.finder_box);
  f(Path{"contact_normals"}, c.contact_normals);
  f(Path{"contact_points"}, c.contact_points);
  f(Path{"record_evaluations"}, c.record_evaluations);
  f(Path{"method"}, c.search.method.name);
  f(Path{"budget"}, c.search.budget);
  f(Path{"seed"}, c.search.seed);
  f(Path{"threads"}, c.search.threads);
  f(Path{"batch_size"}, c.search.batch_size);
  f(Path{"sigma"}, c.search.sigma);
  f(Path{"per_gene_probability"}, c.search.per_gene_probability);
  f(Path{"resample_invalid"}, c.search.resample_invalid);
  f(Path{"seed_random_baseline"}, c.search.seed_random_baseline);
  f(Path{"reuse_results"}, c.search.reuse_results);
  f(Path{"cell_size"}, c.search.cell_size);
  f(Path{"cma", "emitters"}, c.search.cma_emitters);
  f(Path{"cma", "batch"}, c.search.cma_batch);
  f(Path{"cma", "sigma0"}, c.search.cma_sigma0);
  f(Path{"cma", "learning_rate"}, c.search.cma_learning_rate);
  f(Path{"cma", "threshold_min"}, c.search.cma_threshold_min);
  auto& x = c.search.explore;
  f(Path{"explore", "sigmas"}, x.sigmas);
  f(Path{"explore", "iso_line"}, x.iso_line);
  f(Path{"explore", "p_min"}, x.p_min);
  f(Path{"explore", "adaptation"}, x.adaptation);
  f(Path{"explore", "sharpness"}, x.sharpness);
  f(Path{"explore", "learn_first_batch"}, x.learn_first_batch);
  f(Path{"explore", "first_batch"}, x.first_batch);
  f(Path{"explore", "arms_per_component"}, x.arms_per_component);
  f(Path{"explore", "skip_known_cells"}, x.skip_known_cells);
  f(Path{"explore", "settled_after"}, x.settled_after);
  f(Path{"explore", "dead_after"}, x.dead_after);
  f(Path{"explore", "tries"}, x.tries);
  f(Path{"explore", "robust_parents"}, x.robust_parents);
  f(Path{"explore", "robust_reward"}, x.robust_reward);
  f(Path{"explore", "robust_fallback"}, x.robust_fallback);
  f(Path{"explore", "robust_retry"}, x.robust_retry);
  f(Path{"explore", "retry_sigma"}, x.retry_sigma);
  f(Path{"explore", "shares_of_valid"}, x.shares_of_valid);
  f(Path{"explore", "resample_missing"}, x.resample_missing);
  f(Path{"explore", "evaluation_cost"}, x.evaluation_cost);
  f(Path{"explore", "redraw_cost"}, x.redraw_cost);
  f(Path{"explore", "valid_cost"}, x.valid_cost);
  f(Path{"explore", "screen"}, x.screen);
  f(Path{"explore", "screen_ratio"}, x.screen_ratio);
  f(Path{"explore", "screen_neighbours"}, x.screen_neighbours);
  f(Path{"explore", "screen_prior"}, x.screen_prior);
  f(Path{"explore", "screen_angle"}, x.screen_angle);
  f(Path{"explore", "screen_choices"}, x.screen_choices);
  f(Path{"explore", "screen_robust_weight"}, x.screen_robust_weight);
  auto& p = c.physics;
  // The preset first: load_run_config applies it before the protocol keys, which override it.
  f(Path{"physics"}, p.physics);
  f(Path{"protocol", "time_step"}, p.time_step);
  f(Path{"protocol", "solver_iterations"}, p.solver_iterations);
  f(Path{"protocol", "gravity"}, p.gravity);
  f(Path{"protocol", "lateral_friction"}, p.lateral_friction);
  f(Path{"protocol", "rolling_friction"}, p.rolling_friction);
  f(Path{"protocol", "spinning_friction"}, p.spinning_friction);
  f(Path{"protocol", "closing_steps"}, p.closing_steps);
  f(Path{"protocol", "closing_still_velocity"}, p.closing_still_velocity);
  f(Path{"protocol", "closing_still_steps"}, p.closing_still_steps);
  f(Path{"protocol", "steps_per_target"}, p.steps_per_target);
  f(Path{"protocol", "world_shake_axes"}, p.world_shake_axes);
  f(Path{"protocol", "hold_max_velocity"}, p.hold_max_velocity);
  f(Path{"protocol", "finger_position_gain"}, p.finger_position_gain);
  f(Path{"protocol", "finger_velocity_gain"}, p.finger_velocity_gain);
  f(Path{"protocol", "max_distance"}, p.max_distance);
  f(Path{"protocol", "overlap_margin"}, p.overlap_margin);
  f(Path{"skip_free_closing"}, p.skip_free_closing);
  f(Path{"protocol", "shakes"}, p.shakes);
  f(Path{"engine"}, c.engine);
  auto& mj = c.mujoco;
  f(Path{"mujoco", "solver"}, mj.solver);
  f(Path{"mujoco", "cone"}, mj.cone);
  f(Path{"mujoco", "iterations"}, mj.iterations);
  f(Path{"mujoco", "tolerance"}, mj.tolerance);
  f(Path{"mujoco", "noslip_iterations"}, mj.noslip_iterations);
  f(Path{"mujoco", "multiccd"}, mj.multiccd);
  f(Path{"mujoco", "contacts"}, mj.contacts);
  f(Path{"mujoco", "condim"}, mj.condim);
  f(Path{"mujoco", "hull_margin"}, mj.hull_margin);
  f(Path{"mujoco", "touch_distance"}, mj.touch_distance);
  f(Path{"mujoco", "solref_timeconst"}, mj.solref_timeconst);
  f(Path{"mujoco", "solref_dampratio"}, mj.solref_dampratio);
  f(Path{"mujoco", "impratio"}, mj.impratio);
  f(Path{"mujoco", "friction_scale"}, mj.friction_scale);
  f(Path{"mujoco", "spinning_scale"}, mj.spinning_scale);
  f(Path{"mujoco", "rolling_scale"}, mj.rolling_scale);
  f(Path{"mujoco", "solimp"}, mj.solimp_dmin, mj.solimp_dmax);
  f(Path{"mujoco", "solimp_width"}, mj.solimp_width);
  auto& dr = p.domain_randomisation;
  f(Path{"domain_randomisation", "trials"}, dr.trials);
  f(Path{"domain_randomisation", "position_sd"}, dr.position_sd);
  f(Path{"domain_randomisation", "orientation_sd"}, dr.orientation_sd);
  f(Path{"domain_randomisation", "rolling_friction"}, dr.rolling_friction_min, dr.rolling_friction_max);
  f(Path{"domain_randomisation", "spinning_friction"}, dr.spinning_friction_min, dr.spinning_friction_max);
}

// yaml-cpp: `node = other` assigns through to the referenced node; walking a path needs reset().
YAML::Node child(const YAML::Node& root, const Path& path) {
  YAML::Node n;
  n.reset(root);
  for (const auto& key : path) {
    if (!n.IsMap() || !n[key]) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node next = n[key];
    n.reset(next);
  }
  return n;
}

struct Reader {
  const YAML::Node& root;
  const std::string& file;
  std::set<std::string>& known;

  template <typename T>
  T as(const YAML::Node& n, const Path& path, const char* type) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw InvalidArgument(file + ": key '" + dotted(path) + "' must be " + type + ", got '" + YAML::Dump(n) + "'");
    }
  }
  void mark(const Path& path) const {
    Path prefix;
    for (const auto& p : path) {
      prefix.push_back(p);
      known.insert(dotted(prefix));
    }
  }
  template <typename T>
  void scalar(const Path& path, T& value, const char* type) const {
    mark(path);
    const YAML::Node n = child(root, path);
    if (!n) return;
    QDGRASP_THROW_UNLESS(n.IsScalar(), file, ": key '", dotted(path), "' must be ", type);
    if constexpr (std::is_unsigned_v<T> && !std::is_same_v<T, bool>) {
      const auto v = as<long long>(n, path, type);
      QDGRASP_THROW_UNLESS(v >= 0, file, ": key '", dotted(path), "' must be >= 0, got ", v);
      value = T(v);
    } else {
      value = as<T>(n, path, type);
    }
  }
  void operator()(const Path& path, std::string& v) const { scalar(path, v, "a string"); }
  void operator()(const Path& path, double& v) const { scalar(path, v, "a number"); }
  void operator()(const Path& path, int& v) const { scalar(path, v, "an integer"); }
  void operator()(const Path& path, bool& v) const { scalar(path, v, "true or false"); }
  void operator()(const Path& path, unsigned& v) const { scalar(path, v, "a non-negative integer"); }
  void operator()(const Path& path, std::size_t& v) const { scalar(path, v, "a non-negative integer"); }
  static_assert(std::is_same_v<std::uint64_t, std::size_t>, "seed (uint64) is read as a size_t");
  void operator()(const Path& path, Vector3& v) const {
    mark(path);
    const YAML::Node n = child(root, path);
    if (!n) return;
    QDGRASP_THROW_UNLESS(n.IsSequence() && n.size() == 3, file, ": key '", dotted(path), "' must be [x, y, z]");
    for (std::size_t i = 0; i < 3; ++i) v[Eigen::Index(i)] = as<double>(n[i], path, "a number");
  }
  void operator()(const Path& path, std::vector<double>& v) const {
    mark(path);
    const YAML::Node n = child(root, path);
    if (!n) return;
    QDGRASP_THROW_UNLESS(n.IsSequence(), file, ": key '", dotted(path), "' must be a list of numbers");
    v.clear();
    for (std::size_t i = 0; i < n.size(); ++i) v.push_back(as<double>(n[i], path, "a list of numbers"));
  }
  void operator()(const Path& path, double& low, double& high) const {
    mark(path);
    const YAML::Node n = child(root, path);
    if (!n) return;
    QDGRASP_THROW_UNLESS(n.IsSequence() && n.size() == 2, file, ": key '", dotted(path), "' must be [low, high]");
    low = as<double>(n[0], path, "a number");
    high = as<double>(n[1], path, "a number");
  }
  void operator()(const Path& path, std::vector<eval::ShakeSpec>& shakes) const {
    mark(path);
    const YAML::Node n = child(root, path);
    if (!n) return;
    QDGRASP_THROW_UNLESS(n.IsSequence(), file, ": key '", dotted(path), "' must be a list of shakes");
    shakes.clear();
    const std::set<std::string> fields = {"name", "mount_joint", "amplitude", "position_gain", "velocity_gain",
                                          "max_velocity", "force"};
    for (std::size_t i = 0; i < n.size(); ++i) {
      const Path at = {path[0], path[1] + "[" + std::to_string(i) + "]"};
      QDGRASP_THROW_UNLESS(n[i].IsMap(), file, ": key '", dotted(at), "' must be a map");
      std::set<std::string> seen;
      for (const auto& kv : n[i]) {
        QDGRASP_THROW_UNLESS(kv.first.IsScalar(), file, ": a key of '", dotted(at), "' is not a plain name: '",
                             YAML::Dump(kv.first), "'");
        const std::string key = kv.first.Scalar();
        QDGRASP_THROW_UNLESS(fields.count(key) != 0, file, ": unknown key '", dotted(at), ".", key, "'");
        QDGRASP_THROW_UNLESS(seen.insert(key).second, file, ": key '", dotted(at), ".", key, "' is given twice");
      }
      eval::ShakeSpec s;
      if (n[i]["name"]) s.name = as<std::string>(n[i]["name"], at, "a string");
      if (n[i]["mount_joint"]) s.mount_joint = as<int>(n[i]["mount_joint"], at, "an integer");
      if (n[i]["amplitude"]) s.amplitude = as<double>(n[i]["amplitude"], at, "a number");
      if (n[i]["position_gain"]) s.position_gain = as<double>(n[i]["position_gain"], at, "a number");
      if (n[i]["velocity_gain"]) s.velocity_gain = as<double>(n[i]["velocity_gain"], at, "a number");
      if (n[i]["max_velocity"]) s.max_velocity = as<double>(n[i]["max_velocity"], at, "a number");
      if (n[i]["force"]) s.force = as<double>(n[i]["force"], at, "a number");
      shakes.push_back(s);
    }
  }
};

struct Writer {
  YAML::Node& root;
  YAML::Node at(const Path& path) const {
    YAML::Node n;
    n.reset(root);
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      YAML::Node next = n[path[i]];
      n.reset(next);
    }
    return n;
  }
  template <typename T>
  void operator()(const Path& path, const T& v) const {
    YAML::Node parent = at(path);
    parent[path.back()] = v;
  }
  void operator()(const Path& path, const Vector3& v) const {
    YAML::Node parent = at(path);
    YAML::Node seq(YAML::NodeType::Sequence);
    for (int i = 0; i < 3; ++i) seq.push_back(v[i]);
    seq.SetStyle(YAML::EmitterStyle::Flow);
    parent[path.back()] = seq;
  }
  void operator()(const Path& path, const double& low, const double& high) const {
    YAML::Node parent = at(path);
    YAML::Node seq(YAML::NodeType::Sequence);
    seq.push_back(low);
    seq.push_back(high);
    seq.SetStyle(YAML::EmitterStyle::Flow);
    parent[path.back()] = seq;
  }
  void operator()(const Path& path, const std::vector<eval::ShakeSpec>& shakes) const {
    YAML::Node parent = at(path);
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& s : shakes) {
      YAML::Node m;
      m["name"] = s.name;
      m["mount_joint"] = s.mount_joint;
      m["amplitude"] = s.amplitude;
      m["position_gain"] = s.position_gain;
      m["velocity_gain"] = s.velocity_gain;
      m["max_velocity"] = s.max_velocity;
      m["force"] = s.force;
      m.SetStyle(YAML::EmitterStyle::Flow);
      seq.push_back(m);
    }
    parent[path.back()] = seq;
  }
};

void check_unknown(const YAML::Node& node, const std::string& prefix, const std::set<std::string>& known,
                   const std::string& file) {
  if (!node.IsMap()) return;
  // yaml-cpp keeps a repeated key and answers lookups with its first value: a file that sets a
  // key twice would run with a value its author may not have meant.
  std::set<std::string> seen;
  for (const auto& kv : node) {
    QDGRASP_THROW_UNLESS(kv.first.IsScalar(), file, ": a key under '", prefix.empty() ? "the top level" : prefix,
                         "' is not a plain name: '", YAML::Dump(kv.first), "'");
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    QDGRASP_THROW_UNLESS(known.count(key) != 0, file, ": unknown key '", key, "'");
    QDGRASP_THROW_UNLESS(seen.insert(key).second, file, ": key '", key, "' is given twice");
    if (kv.second.IsMap()) check_unknown(kv.second, key, known, file);
  }
}

// yaml-cpp 0.7's emitter writes a string holding a carriage return as a plain scalar, which reads
// back without it (found by tests/fuzz/fuzz_run_config.cpp): config.yaml would then name another
// run than the one asked for. No hand, object, path or name needs a control character, so every
// string field refuses them.
struct PrintableStrings {
  static void check(const std::string& key, const std::string& v) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto c = static_cast<unsigned char>(v[i]);
      if (c < 0x20 || c == 0x7f) {
        char code[8];
        std::snprintf(code, sizeof code, "U+%04X", unsigned(c));
        throw InvalidArgument(key + ": must not hold a control character, got " + code + " at byte " +
                              std::to_string(i));
      }
    }
  }
  void operator()(const Path& path, const std::string& v) const { check(dotted(path), v); }
  void operator()(const Path& path, const std::vector<eval::ShakeSpec>& shakes) const {
    for (std::size_t i = 0; i < shakes.size(); ++i)
      check(dotted(path) + "[" + std::to_string(i) + "].name", shakes[i].name);
  }
  template <typename T>
  void operator()(const Path&, const T&) const {}
  void operator()(const Path&, const double&, const double&) const {}
};

}  // namespace

void RunConfig::validate() const {
  visit_fields(*this, PrintableStrings{});
  search.validate();
  physics.validate();
  {
    const auto& names = eval::engine_names();
    QDGRASP_THROW_UNLESS(std::find(names.begin(), names.end(), engine) != names.end(),
                         "engine: must be bullet, mujoco or both, got '", engine, "'");
  }
  mujoco.validate();
  QDGRASP_THROW_UNLESS(!hand.empty(), "hand: must not be empty");
  QDGRASP_THROW_UNLESS(!object.empty(), "object: must not be empty");
  QDGRASP_THROW_UNLESS(std::isfinite(object_mass) && object_mass >= 0.0, "object_mass: must be >= 0 (kg), got ",
                       object_mass);
  QDGRASP_THROW_UNLESS(std::isfinite(object_scale) && object_scale > 0.0, "object_scale: must be > 0, got ",
                       object_scale);
  QDGRASP_THROW_UNLESS(std::isfinite(object_density) && object_density >= 0.0,
                       "object_density: must be >= 0 (kg/m^3), got ", object_density);
  (void)parse_frame(reference_frame, "reference_frame");
  QDGRASP_THROW_UNLESS(finder_box == "seed" || finder_box == "object", "finder_box: must be seed or object, got '",
                       finder_box, "'");
  QDGRASP_THROW_UNLESS(contact_normals == "seed" || contact_normals == "surface",
                       "contact_normals: must be seed or surface, got '", contact_normals, "'");
  QDGRASP_THROW_UNLESS(contact_points.empty() || contact_normals == "seed", "contact_points: given contact points "
                       "take the seed's normal rule (contact_normals: seed), got '", contact_normals, "'");
}

geometry::ObjectLoadOptions RunConfig::object_options() const {
  geometry::ObjectLoadOptions o;
  o.mass = object_mass;
  o.density = object_density;
  o.scale = geometry::Vector3::Constant(object_scale);
  return o;
}

prior::PriorSceneOptions RunConfig::scene_options() const {
  validate();
  if (!contact_points.empty()) return seed_scene_options(read_seed_scene(contact_points));
  prior::PriorSceneOptions o;
  o.finder_box = finder_box == "seed" ? prior::FinderBox::Seed : prior::FinderBox::Object;
  o.normals = contact_normals == "seed" ? prior::ContactNormals::Seed : prior::ContactNormals::Surface;
  return o;
}

namespace {

RunConfig read_run_config(const YAML::Node& root, const std::string& name, RunConfig base) {
  QDGRASP_THROW_UNLESS(root.IsMap() || root.IsNull(), name, ": a run configuration is a map of keys");
  std::set<std::string> known = {"qdgrasp_version"};
  // `physics: <preset>` sets its fields first (eval::apply_physics_preset); `protocol:` keys given
  // beside it override them.
  if (root.IsMap() && root["physics"]) {
    std::string preset;
    Reader{root, name, known}(Path{"physics"}, preset);
    try {
      eval::apply_physics_preset(base.physics, preset);
    } catch (const Error& e) {
      throw InvalidArgument(name + ": key 'physics': " + e.what());
    }
  }
  visit_fields(base, Reader{root, name, known});
  check_unknown(root, "", known, name);
  try {
    base.search.method = pipeline::parse_method(base.search.method.name);
    base.validate();
  } catch (const Error& e) {
    throw InvalidArgument(name + ": " + e.what());
  }
  return base;
}

}  // namespace

RunConfig load_run_config(const std::filesystem::path& file, RunConfig base) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(file.string() + ": " + e.what());
  }
  return read_run_config(root, file.string(), std::move(base));
}

RunConfig parse_run_config(const std::string& text, const std::string& source, RunConfig base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(source + ": " + e.what());
  }
  return read_run_config(root, source, std::move(base));
}

std::string run_config_yaml(const RunConfig& config) {
  YAML::Node root;
  root["qdgrasp_version"] = std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                            std::to_string(kVersionPatch);
  RunConfig copy = config;
  visit_fields(copy, Writer{root});
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

}  // namespace qdgrasp::io
