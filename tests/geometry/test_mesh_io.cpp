#include <catch2/catch.hpp>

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
