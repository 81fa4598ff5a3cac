#include <catch2/catch.hpp>

#include <cstring>

#include "qdgrasp/geometry/mesh_io.hpp"
#include "test_support.hpp"

using namespace qdgrasp::geometry;
using qdgrasp::test::ScratchDir;

namespace {
// Two unit tetrahedra as separate OBJ groups, as a V-HACD file has them.
const char* kTwoGroups = R"(# two convex parts
o convex_0
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
f 1 3 2
f 1 2 4
f 1 4 3
f 2 3 4
o convex_1
v 2 0 0
v 3 0 0
v 2 1 0
v 2 0 1
f 5 7 6
f 5 6 8
f 5 8 7
f 6 7 8
)";
}  // namespace

TEST_CASE("load_mesh keeps the groups of an OBJ as separate parts", "[geometry][io]") {
  ScratchDir dir("mesh_io");
  const auto file = dir.write("parts.obj", kTwoGroups);
  const LoadedMesh mesh = load_mesh(file);
  REQUIRE(mesh.parts.size() == 2);
  CHECK(mesh.part_names[0] == "convex_0");
  CHECK(mesh.part_names[1] == "convex_1");
  for (const auto& part : mesh.parts) {
    CHECK(part.vertex_count() == 4);
    CHECK(part.is_closed());
    CHECK(part.is_convex());
    CHECK(part.signed_volume() == Approx(1.0 / 6.0));
  }
  CHECK(mesh.parts[1].bounds().min.isApprox(Vector3(2, 0, 0)));
  CHECK(mesh.merged().triangle_count() == 8);
  CHECK(mesh.degenerate_triangles == 0);
  // Scale from the URDF <mesh scale>.
  const LoadedMesh scaled = load_mesh(file, {Vector3(2, 2, 2)});
  CHECK(scaled.parts[0].signed_volume() == Approx(8.0 / 6.0));
}

TEST_CASE("load_mesh reads STL and PLY, welds soups and drops degenerate triangles", "[geometry][io]") {
  ScratchDir dir("mesh_io");
  const auto stl = dir.write("tet.stl", R"(solid tet
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
endsolid tet
)");
  const LoadedMesh mesh = load_mesh(stl);
  REQUIRE(mesh.parts.size() == 1);
  CHECK(mesh.parts[0].vertex_count() == 4);
  CHECK(mesh.parts[0].triangle_count() == 4);
  CHECK(mesh.degenerate_triangles == 1);
  CHECK(mesh.parts[0].is_closed());
  const auto ply = dir.write("tri.ply", R"(ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 2
)");
  const LoadedMesh flat = load_mesh(ply);
  CHECK(flat.parts[0].triangle_count() == 1);
  CHECK(flat.parts[0].surface_area() == Approx(0.5));
}

namespace {
std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | ((i + 1 < bytes.size() ? bytes[i + 1] : 0) << 8) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[v & 63] : '=';
  }
  return out;
}
}  // namespace

TEST_CASE("load_mesh reads glTF 2.0 (a tetrahedron with an embedded buffer)", "[geometry][io]") {
  // 4 float32 positions (48 bytes) then 12 uint16 indices (24 bytes).
  const float positions[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  const std::uint16_t indices[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
  std::vector<unsigned char> bytes(72);
  std::memcpy(bytes.data(), positions, 48);
  std::memcpy(bytes.data() + 48, indices, 24);
  const std::string gltf = R"({"asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "tet"}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
  "buffers": [{"byteLength": 72, "uri": "data:application/octet-stream;base64,)" + base64(bytes) + R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]},
                {"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}]})";
  ScratchDir dir("mesh_io");
  const LoadedMesh mesh = load_mesh(dir.write("tet.gltf", gltf));
  REQUIRE(mesh.parts.size() == 1);
  CHECK(mesh.parts[0].triangle_count() == 4);
  CHECK(mesh.parts[0].is_closed());
  CHECK(std::abs(mesh.parts[0].signed_volume()) == Approx(1.0 / 6.0));
}

TEST_CASE("load_mesh: bad input names the file and the value", "[geometry][io]") {
  ScratchDir dir("mesh_io");
  CHECK_THROWS_WITH(load_mesh(dir.path / "missing.obj"), Catch::Contains("missing.obj: mesh file not found"));
  const auto no_faces = dir.write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  CHECK_THROWS_WITH(load_mesh(no_faces), Catch::Contains("points.obj") &&
                                             (Catch::Contains("no triangles") || Catch::Contains("cannot read")));
  const auto garbage = dir.write("garbage.stl", "this is not a mesh");
  CHECK_THROWS_AS(load_mesh(garbage), qdgrasp::Error);
  const auto ok = dir.write("parts.obj", kTwoGroups);
  CHECK_THROWS_WITH(load_mesh(ok, {Vector3(1, 0, 1)}), Catch::Contains("scale must be > 0") && Catch::Contains("(1, 0, 1)"));
  CHECK_THROWS_WITH(load_mesh(ok, {Vector3(1, -1, 1)}), Catch::Contains("parts.obj"));
}

TEST_CASE("load_mesh reads OFF, and refuses the OFF files that crash assimp 5.2.5's reader (issue 18)",
          "[geometry][io][hostile]") {
  ScratchDir dir("mesh_io");
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  // The header as ModelNet writes it (keyword and counts on one line), a comment, a blank line,
  // a colour after a face: read, closed, volume 1/6.
  const LoadedMesh tet = load_mesh(dir.write("tet.off", "OFF 4 4 6\n# a tetrahedron\n\n" + vertices + faces));
  REQUIRE(tet.parts.size() == 1);
  CHECK(tet.parts[0].triangle_count() == 4);
  CHECK(tet.parts[0].is_closed());
  CHECK(std::abs(tet.parts[0].signed_volume()) == Approx(1.0 / 6.0));
  CHECK(load_mesh(dir.write("quad.off", "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                        "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7 255 0 0\n"))
            .parts[0].triangle_count() == 12);
  // What assimp's reader trusted (tests/fuzz/regressions/mesh): fewer faces than declared, a face
  // naming a vertex the file lacks or fewer vertices than it says, more than nine vertices (which
  // it dropped), a line beyond its buffer, counts that are no numbers.
  CHECK_THROWS_WITH(load_mesh(dir.write("short.off", "OFF\n4 5 0\n" + vertices + faces)),
                    Catch::Contains("short.off: line ") && Catch::Contains("declares 4 vertices and 5 faces; the file has 4 and 4"));
  CHECK_THROWS_WITH(load_mesh(dir.write("index.off", "OFF\n4 4 0\n" + vertices + "3 0 2 4\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")),
                    Catch::Contains("index.off: line 7: face 1: vertex '4' is not one of the 4"));
  CHECK_THROWS_WITH(load_mesh(dir.write("few.off", "OFF\n4 4 0\n" + vertices + "3 3\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")),
                    Catch::Contains("few.off: line 7: face 1 names fewer than its 3 vertices"));
  CHECK_THROWS_WITH(load_mesh(dir.write("ten.off", "OFF\n4 1 0\n" + vertices + "10 0 1 2 3 0 1 2 3 0 1\n")),
                    Catch::Contains("ten.off: line 7: face 1 must start with its number of vertices, 1 to 9"));
  CHECK_THROWS_WITH(load_mesh(dir.write("long.off", "OFF\n4 4 0\n" + vertices + "3 0 2 1" + std::string(5000, ' ') + "\n" + faces)),
                    Catch::Contains("long.off: line 7: a line of 5007 bytes"));
  CHECK_THROWS_WITH(load_mesh(dir.write("counts.off", "OFF\nfour 4 0\n" + vertices + faces)),
                    Catch::Contains("counts.off: line 2: the counts of vertices, faces and edges must be whole numbers"));
  CHECK_THROWS_WITH(load_mesh(dir.write("vertex.off", "OFF\n4 4 0\n0 0 0\n1 0 x\n0 1 0\n0 0 1\n" + faces)),
                    Catch::Contains("vertex.off: line 4: vertex 2: 'x' is no number"));
}
