// Mesh loading through assimp (see include/qdgrasp/geometry/mesh_io.hpp).
#include "qdgrasp/geometry/mesh_io.hpp"

#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <vector>

#include "qdgrasp/common/isolated.hpp"

namespace qdgrasp::geometry {

namespace {

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

/// The file's own coordinates (before node transforms and scale), as assimp holds them.
struct RawExtent {
  double max_abs = 0.0;
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = -min;
};

void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent,
             const Vector3& scale, LoadedMesh& out, RawExtent& raw, int depth = 0) {
  // A node tree deeper than any real file: a malformed one (recursion would exhaust the stack).
  QDGRASP_THROW_UNLESS(depth < 1000, out.source, ": the file's node tree is deeper than 1000 levels");
  const Eigen::Matrix4d world = parent * to_eigen(node.mTransformation);
  if (node.mNumMeshes > 0) {
    TriangleMesh part;
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      QDGRASP_THROW_UNLESS(node.mMeshes[k] < scene.mNumMeshes, out.source, ": a node refers to mesh ", node.mMeshes[k],
                           " of ", scene.mNumMeshes);
      const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
      TriangleMesh piece;
      piece.vertices.resize(3, mesh.mNumVertices);
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const Eigen::Vector4d p(mesh.mVertices[v].x, mesh.mVertices[v].y, mesh.mVertices[v].z, 1.0);
        if (p.allFinite()) {
          raw.max_abs = std::max(raw.max_abs, p.head<3>().cwiseAbs().maxCoeff());
          raw.min = raw.min.cwiseMin(p.head<3>());
          raw.max = raw.max.cwiseMax(p.head<3>());
        }
        piece.vertices.col(v) = (world * p).head<3>().cwiseProduct(scale);
      }
      // Only triangles: points and lines (assimp's view of degenerate faces) are dropped.
      std::vector<Eigen::Vector3i> faces;
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices == 3) {
          // assimp does not check every importer's indices (a malformed PLY names vertices it lacks).
          for (unsigned k3 = 0; k3 < 3; ++k3) {
            QDGRASP_THROW_UNLESS(face.mIndices[k3] < mesh.mNumVertices, out.source, ": face ", f, " of mesh '",
                                 mesh.mName.C_Str(), "' refers to vertex ", face.mIndices[k3], " of ", mesh.mNumVertices);
          }
          faces.emplace_back(static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[1]),
                             static_cast<int>(face.mIndices[2]));
        } else {
          ++out.degenerate_triangles;
        }
      }
      piece.triangles.resize(3, static_cast<Eigen::Index>(faces.size()));
      for (std::size_t f = 0; f < faces.size(); ++f) piece.triangles.col(static_cast<Eigen::Index>(f)) = faces[f];
      part.append(piece);
    }
    // A mirroring transform (negative scale) flips the winding; restore outward orientation.
    if (world.topLeftCorner<3, 3>().determinant() * scale.prod() < 0.0) part.flip_orientation();
    part.weld();
    out.degenerate_triangles += part.remove_degenerate_triangles();
    if (!part.empty()) {
      out.parts.push_back(std::move(part));
      out.part_names.emplace_back(node.mName.C_Str());
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], world, scale, out, raw, depth + 1);
}

/// Throws naming the file and line unless an OFF file is one that assimp 5.2.5's OFF reader
/// (Debian's) reads within its arrays. That reader trusts the header: a file with fewer vertex or
/// face lines than it declares, a line longer than its 4,096-byte buffer, or a face of more than
/// nine vertices (dropped silently) left faces unset or read past the buffer, a crash of the
/// reader process (found by tests/fuzz, fuzz_mesh). The file is read as that reader reads it: the
/// header as tokens ([ST][C][N][4][n]OFF, counts of vertices, faces and edges; comments allowed),
/// then one vertex per line and one face per line ("k i_1 ... i_k"), empty lines skipped.
void check_off_file(const std::string& name) {
  std::ifstream in(name, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> lines;  // lines[i] is line i + 1
  for (std::size_t at = 0; at <= text.size();) {
    const std::size_t end = std::min(text.find_first_of("\r\n", at), text.size());
    lines.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  const auto fail = [&](std::size_t line, const auto&... what) -> void {
    throw Error(detail::concat(name, ": line ", line + 1, ": ", what...,
                               " (an OFF file: the header, then one vertex and one face per line)"));
  };
  const auto tokens_of = [](const std::string& line) {
    std::vector<std::string> out;
    std::istringstream words(line.substr(0, line.find('#')));
    for (std::string w; words >> w;) out.push_back(w);
    return out;
  };
  const auto whole = [](const std::string& token, unsigned long long& value) {
    char* end = nullptr;
    errno = 0;
    value = std::strtoull(token.c_str(), &end, 10);
    return !token.empty() && token[0] != '-' && errno == 0 && *end == '\0';
  };
  // The header: tokens up to the edge count, over as many lines as they take.
  std::size_t line = 0;
  std::vector<std::string> header;
  bool keyword = false;
  std::size_t first = 0;  // where the counts of vertices, faces and edges start: 1 after nOFF's dimension
  for (; line < lines.size() && header.size() < first + 3; ++line) {
    for (std::string token : tokens_of(lines[line])) {
      if (header.empty() && !keyword) {
        std::size_t k = 0;
        for (const char* flag : {"ST", "C", "N", "4", "n"}) {
          if (token.compare(k, std::strlen(flag), flag) == 0) k += std::strlen(flag);
        }
        if (token.compare(k, 3, "OFF") == 0) {
          keyword = true;
          if (token.find('n') < k) first = 1;
          token = token.substr(k + 3);
          if (token.empty()) continue;
        }
      }
      if (header.size() < first + 3) header.push_back(token);
    }
  }
  if (header.size() < first + 3) fail(lines.size() - 1, "the header ends before the counts of vertices, faces and edges");
  unsigned long long vertices = 0, faces = 0, edges = 0;
  if (!whole(header[first], vertices) || !whole(header[first + 1], faces) || !whole(header[first + 2], edges)) {
    fail(line - 1, "the counts of vertices, faces and edges must be whole numbers, got '", header[first], " ",
         header[first + 1], " ", header[first + 2], "'");
  }
  if (vertices == 0 || faces == 0 || vertices > 10'000'000 || faces > 10'000'000) {
    fail(line - 1, "the counts of vertices and faces must be 1 to 10^7, got ", vertices, " and ", faces);
  }
  // The body, line by line: comments and blank lines before it are skipped, as the reader does;
  // within it only empty lines are (a comment there would be read as a vertex or a face).
  while (line < lines.size() && tokens_of(lines[line]).empty()) ++line;
  unsigned long long read_vertices = 0, read_faces = 0;
  for (; line < lines.size() && read_faces < faces; ++line) {
    if (lines[line].size() > 4000) fail(line, "a line of ", lines[line].size(), " bytes (at most 4,000)");
    if (lines[line].empty()) continue;
    const std::vector<std::string> t = tokens_of(lines[line]);
    if (read_vertices < vertices) {
      if (t.size() < 3) fail(line, "vertex ", read_vertices + 1, " needs three coordinates");
      for (std::size_t c = 0; c < 3; ++c) {
        char* end = nullptr;
        (void)std::strtod(t[c].c_str(), &end);
        if (*end != '\0') fail(line, "vertex ", read_vertices + 1, ": '", t[c], "' is no number");
      }
      ++read_vertices;
      continue;
    }
    unsigned long long k = 0;
    if (t.empty() || !whole(t[0], k) || k < 1 || k > 9) {
      fail(line, "face ", read_faces + 1, " must start with its number of vertices, 1 to 9 (assimp's limit), got '",
           t.empty() ? std::string() : t[0], "'");
    }
    if (t.size() < k + 1) fail(line, "face ", read_faces + 1, " names fewer than its ", k, " vertices");
    for (std::size_t i = 1; i <= k; ++i) {
      unsigned long long v = 0;
      if (!whole(t[i], v) || v >= vertices) {
        fail(line, "face ", read_faces + 1, ": vertex '", t[i], "' is not one of the ", vertices);
      }
    }
    ++read_faces;
  }
  if (read_faces < faces) {
    fail(lines.size() - 1, "the header declares ", vertices, " vertices and ", faces,
         " faces; the file has ", read_vertices, " and ", read_faces);
  }
}

/// The file through assimp, in this process.
LoadedMesh read_with_assimp(const std::string& name, const MeshLoadOptions& options) {
  Assimp::Importer importer;
  // Match Bullet's URDF importer on COLLADA: keep <unit meter>, ignore <up_axis>.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No aiProcess_FindDegenerates: its area test would also drop legitimately tiny triangles of
  // metre-scale meshes. Our weld + remove_degenerate_triangles drops exactly the repeated-vertex
  // and zero-area ones, and counts them.
  std::string extension = std::filesystem::path(name).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == ".off") check_off_file(name);
  const aiScene* scene = importer.ReadFile(name, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(name + ": cannot read mesh: " + importer.GetErrorString());
  }
  // Triangulate trusts each mesh's mPrimitiveTypes, which some of assimp's readers get wrong on
  // malformed files (an OFF whose face lines are short says "polygons" of three or fewer
  // vertices): Debian's assimp 5.2.5 then aborts on an assertion (found by tests/fuzz,
  // fuzz_mesh). The types are recomputed from the faces themselves before the step runs; a
  // well-formed file's are unchanged.
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    aiMesh* mesh = scene->mMeshes[m];  // the importer's own scene, const only in its interface
    if (mesh == nullptr || mesh->mFaces == nullptr) continue;
    unsigned types = 0;
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const unsigned n = mesh->mFaces[f].mNumIndices;
      if (n > 0) types |= unsigned(AI_PRIMITIVE_TYPE_FOR_N_INDICES(n));
    }
    mesh->mPrimitiveTypes = types;
  }
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw Error(name + ": cannot read mesh: " + importer.GetErrorString());
  }
  LoadedMesh out;
  out.source = name;
  RawExtent raw;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), options.scale, out, raw);
  // assimp (Debian's build) holds coordinates as 32-bit floats, whose spacing grows with the
  // distance from the origin: a 5 cm object 10^6 units away is read on a 6 cm lattice and falls
  // apart (not closed, degenerate). A mesh whose coordinates are that coarse against its own
  // size is refused, naming the distance, rather than simulated as something else.
  const double size = (raw.max - raw.min).maxCoeff();
  if (size > 0.0) {
    const auto far = static_cast<float>(raw.max_abs);
    const double spacing = double(std::nextafter(far, std::numeric_limits<float>::infinity())) - double(far);
    QDGRASP_THROW_UNLESS(spacing <= 1e-4 * size, name, ": the mesh is ", size, " units across but lies up to ",
                         raw.max_abs, " units from the file's origin; assimp reads coordinates as 32-bit floats, ",
                         "which there are ", spacing, " units apart (more than 1/10,000 of the mesh's size): ",
                         "move the mesh near its origin");
  }
  return out;
}

// A LoadedMesh as bytes, from the reader process to its parent: counts, then raw arrays.
template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
template <typename T>
T take(const std::string& in, std::size_t& at) {
  QDGRASP_THROW_UNLESS(at + sizeof(T) <= in.size(), "mesh reader: truncated answer");
  T v;
  std::memcpy(&v, in.data() + at, sizeof v);
  at += sizeof v;
  return v;
}

std::string serialise(const LoadedMesh& m) {
  std::string out;
  put(out, std::uint64_t(m.degenerate_triangles));
  put(out, std::uint64_t(m.parts.size()));
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    const auto& p = m.parts[i];
    put(out, std::uint64_t(p.vertices.cols()));
    put(out, std::uint64_t(p.triangles.cols()));
    put(out, std::uint64_t(m.part_names[i].size()));
    out.append(m.part_names[i]);
    out.append(reinterpret_cast<const char*>(p.vertices.data()), std::size_t(p.vertices.size()) * sizeof(double));
    out.append(reinterpret_cast<const char*>(p.triangles.data()), std::size_t(p.triangles.size()) * sizeof(int));
  }
  return out;
}

LoadedMesh deserialise(const std::string& in, const std::string& name) {
  LoadedMesh m;
  m.source = name;
  std::size_t at = 0;
  m.degenerate_triangles = std::size_t(take<std::uint64_t>(in, at));
  const auto parts = take<std::uint64_t>(in, at);
  for (std::uint64_t i = 0; i < parts; ++i) {
    const auto nv = take<std::uint64_t>(in, at), nt = take<std::uint64_t>(in, at), nn = take<std::uint64_t>(in, at);
    const std::size_t bytes = nn + nv * 3 * sizeof(double) + nt * 3 * sizeof(int);
    QDGRASP_THROW_UNLESS(at + bytes <= in.size(), "mesh reader: truncated answer");
    m.part_names.emplace_back(in.substr(at, nn));
    at += nn;
    TriangleMesh p;
    p.vertices.resize(3, Eigen::Index(nv));
    p.triangles.resize(3, Eigen::Index(nt));
    if (nv > 0) std::memcpy(p.vertices.data(), in.data() + at, nv * 3 * sizeof(double));
    at += nv * 3 * sizeof(double);
    if (nt > 0) std::memcpy(p.triangles.data(), in.data() + at, nt * 3 * sizeof(int));
    at += nt * 3 * sizeof(int);
    m.parts.push_back(std::move(p));
  }
  return m;
}

}  // namespace

LoadedMesh mesh_from_arrays(std::string source, Eigen::Matrix3Xd vertices, Eigen::Matrix3Xi triangles) {
  LoadedMesh out;
  out.source = std::move(source);
  const Eigen::Index n = vertices.cols();
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    for (int k = 0; k < 3; ++k) {
      QDGRASP_THROW_UNLESS(triangles(k, t) >= 0 && triangles(k, t) < n, out.source, ": triangle ", t,
                           " refers to vertex ", triangles(k, t), " of ", n);
    }
  }
  TriangleMesh part;
  part.vertices = std::move(vertices);
  part.triangles = std::move(triangles);
  part.validate(out.source);
  part.weld();
  out.degenerate_triangles = part.remove_degenerate_triangles();
  QDGRASP_THROW_UNLESS(!part.empty(), out.source, ": mesh has no triangles (", out.degenerate_triangles,
                       " degenerate ones dropped: repeated vertices or zero area)");
  out.parts.push_back(std::move(part));
  out.part_names.emplace_back("mesh");
  return out;
}

LoadedMesh load_mesh(const std::filesystem::path& file, const MeshLoadOptions& options) {
  const std::string name = file.string();
  std::error_code ec;  // a path the system refuses (too long, ...) is a bad input, not a crash
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(file, ec), name, ": mesh file not found",
                       ec ? " (" + ec.message() + ")" : std::string());
  QDGRASP_THROW_UNLESS(std::ifstream(file).good(), name, ": mesh file is not readable");
  QDGRASP_THROW_UNLESS((options.scale.array() > 0.0).all() && options.scale.allFinite(), name,
                       ": scale must be > 0 on every axis, got (", options.scale.x(), ", ",
                       options.scale.y(), ", ", options.scale.z(), ")");
  // assimp runs in a reader process of its own (common/isolated.hpp): some malformed files make
  // it loop forever or crash, and that must end in an error naming the file, not in a hung run.
  const LoadedMesh out =
      options.isolate ? deserialise(run_isolated([&] { return serialise(read_with_assimp(name, options)); },
                                                 reader_timeout_seconds(), name),
                                    name)
                      : read_with_assimp(name, options);
  QDGRASP_THROW_UNLESS(!out.parts.empty(), name, ": mesh has no triangles",
                       out.degenerate_triangles > 0
                           ? " (" + std::to_string(out.degenerate_triangles) + " degenerate ones dropped: repeated vertices, zero area, points or lines)"
                           : std::string());
  for (const auto& part : out.parts) part.validate(name);
  return out;
}

}  // namespace qdgrasp::geometry
