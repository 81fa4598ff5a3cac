// Private to the compiled components: reading a URDF and resolving its <mesh> elements (shared by
// the object and the hand loaders, so both accept and refuse the same things).
#pragma once

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <utility>
#include <string>

#include "qdgrasp/geometry/triangle_mesh.hpp"

namespace qdgrasp::detail {

struct UrdfMeshRef {
  std::filesystem::path file;
  geometry::Vector3 scale = geometry::Vector3::Ones();
};

/// The mesh file (relative paths resolved against the URDF's folder) and its scale; throws
/// naming the URDF and `where` for a non-positive scale or a package:// URI.
[[nodiscard]] inline UrdfMeshRef resolve_urdf_mesh(const urdf::Mesh& mesh, const std::filesystem::path& urdf_file,
                                                   const std::string& where) {
  const geometry::Vector3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
  QDGRASP_THROW_UNLESS((scale.array() > 0.0).all(), urdf_file.string(), ": ", where, " <mesh scale> must be > 0, got (",
                       scale.x(), ", ", scale.y(), ", ", scale.z(), ")");
  QDGRASP_THROW_UNLESS(mesh.filename.rfind("package://", 0) != 0, urdf_file.string(), ": ", where, " filename '",
                       mesh.filename, "' uses package://, which qdgrasp does not resolve");
  std::filesystem::path file = mesh.filename;
  if (file.is_relative()) file = urdf_file.parent_path() / file;
  return {file, scale};
}

/// Throws naming the URDF unless `text` is UTF-8 without NUL bytes. urdfdom parses with TinyXML
/// 2.6, which skips a multi-byte character by its lead byte's length: a 0xff near the end of a
/// file reads past the end of the buffer (found by tests/fuzz, fuzz_urdf). A URDF is XML, and XML
/// is text in UTF-8 (or ASCII), so anything else is refused before it reaches the parser.
inline void check_urdf_text(const std::string& text, const std::filesystem::path& urdf_file) {
  std::size_t i = 0;
  std::size_t line = 1;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xe ? 3 : (c >> 3) == 0x1e ? 4 : 0;
    bool ok = c != 0 && length != 0 && i + length <= text.size();
    for (std::size_t k = 1; ok && k < length; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    QDGRASP_THROW_UNLESS(ok, urdf_file.string(), ": line ", line, ": byte ", i, " (0x", std::hex, unsigned(c), std::dec,
                         ") is not text (a URDF is XML in UTF-8)");
    if (c == '\n') ++line;
    i += length;
  }
}

/// Throws naming the URDF unless its joints make a forest: no link is the child of two joints and
/// no chain of parents goes round. urdfdom accepts a loop cut off from the root (and keeps only
/// the last of two parents), and its links hold their children by shared_ptr, so a loop is a
/// reference cycle: a refused URDF leaked its links, also inside urdfdom when a loop through the
/// root makes it fail (found by the sanitizer build). The joints are read here, with the TinyXML
/// that urdfdom itself uses, before urdfdom builds anything; malformed XML and joints without a
/// parent or child are left to urdfdom's own messages.
inline void check_urdf_tree(const std::string& text, const std::filesystem::path& urdf_file) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  const TiXmlElement* robot = document.Error() ? nullptr : document.FirstChildElement("robot");
  if (robot == nullptr) return;
  struct Parent {
    std::string joint, link;
  };
  std::map<std::string, Parent> parent_of;  // child link -> the joint naming it and that joint's parent
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    const char* name = joint->Attribute("name");
    const char* parent_link = parent ? parent->Attribute("link") : nullptr;
    const char* child_link = child ? child->Attribute("link") : nullptr;
    if (name == nullptr || parent_link == nullptr || child_link == nullptr) continue;
    const auto [it, first] = parent_of.emplace(child_link, Parent{name, parent_link});
    QDGRASP_THROW_UNLESS(first, urdf_file.string(), ": link '", child_link, "' is the child of two joints ('",
                         it->second.joint, "' and '", name, "'; a URDF is a tree)");
  }
  // Each link has at most one parent, so following parents either ends at a root or enters a loop.
  std::set<std::string> ends_at_root;
  for (const auto& start : parent_of) {
    std::set<std::string> chain;
    for (std::string link = start.first; !ends_at_root.count(link);) {
      QDGRASP_THROW_UNLESS(chain.insert(link).second, urdf_file.string(), ": the joints form a loop at link '", link,
                           "' (joint '", parent_of.at(link).joint, "'; a URDF is a tree)");
      const auto up = parent_of.find(link);
      if (up == parent_of.end()) break;
      link = up->second.link;
    }
    ends_at_root.insert(chain.begin(), chain.end());
  }
}

/// The URDF model of `text` read from `urdf_file`, after the checks above; throws naming the file
/// when urdfdom refuses it (its own message is printed above ours).
[[nodiscard]] inline urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& text,
                                                              const std::filesystem::path& urdf_file) {
  check_urdf_text(text, urdf_file);
  check_urdf_tree(text, urdf_file);
  // urdfdom warns through console_bridge about things the simulation never reads (undefined
  // visual materials: 16 lines for the Barrett preset); its errors still print. The level is
  // process-wide, so it is restored for the code that links qdgrasp.
  struct QuietWarnings {
    console_bridge::LogLevel level = console_bridge::getLogLevel();
    QuietWarnings() { console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR); }
    ~QuietWarnings() { console_bridge::setLogLevel(level); }
    QuietWarnings(const QuietWarnings&) = delete;
    QuietWarnings& operator=(const QuietWarnings&) = delete;
  };
  urdf::ModelInterfaceSharedPtr model;
  {
    const QuietWarnings quiet;
    model = urdf::parseURDF(text);
  }
  QDGRASP_THROW_UNLESS(model != nullptr, urdf_file.string(), ": URDF parse error (see the message above from urdfdom)");
  return model;
}

/// Throws naming the URDF and the link when its <inertial> is broken: a mass that is negative or
/// not finite, or an inertia tensor with a negative or non-finite moment. The tensor itself is
/// not used (pybullet, and qdgrasp after it, takes a link's inertia from its collision shape:
/// seed protocol 2), and zeros are common placeholders in vendor files, so zero is accepted; a
/// negative moment is no body at all, a sign the file is not what its author meant.
inline void check_urdf_inertial(const urdf::Inertial& inertial, const std::filesystem::path& urdf_file,
                                const std::string& link) {
  QDGRASP_THROW_UNLESS(std::isfinite(inertial.mass) && inertial.mass >= 0.0, urdf_file.string(), ": link '", link,
                       "' <inertial><mass value> must be >= 0, got ", inertial.mass);
  const std::pair<const char*, double> moments[] = {{"ixx", inertial.ixx}, {"iyy", inertial.iyy}, {"izz", inertial.izz}};
  for (const auto& [name, value] : moments) {
    QDGRASP_THROW_UNLESS(std::isfinite(value) && value >= 0.0, urdf_file.string(), ": link '", link,
                         "' <inertial><inertia ", name, "> must be >= 0, got ", value);
  }
  const std::pair<const char*, double> products[] = {{"ixy", inertial.ixy}, {"ixz", inertial.ixz}, {"iyz", inertial.iyz}};
  for (const auto& [name, value] : products) {
    QDGRASP_THROW_UNLESS(std::isfinite(value), urdf_file.string(), ": link '", link, "' <inertial><inertia ", name,
                         "> must be finite, got ", value);
  }
}

}  // namespace qdgrasp::detail
