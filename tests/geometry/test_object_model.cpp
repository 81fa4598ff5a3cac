#include <catch2/catch.hpp>

#include "qdgrasp/geometry/builtin_objects.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "test_support.hpp"

using namespace qdgrasp::geometry;
using qdgrasp::test::ScratchDir;

namespace {

/// Writes a mesh as OBJ, one `o` group per part.
std::string to_obj(const std::vector<TriangleMesh>& parts) {
  std::ostringstream out;
  out.precision(17);
  int offset = 1;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    out << "o part_" << p << "\n";
    for (Eigen::Index v = 0; v < parts[p].vertices.cols(); ++v) {
      out << "v " << parts[p].vertices(0, v) << " " << parts[p].vertices(1, v) << " " << parts[p].vertices(2, v) << "\n";
    }
    for (Eigen::Index t = 0; t < parts[p].triangles.cols(); ++t) {
      out << "f " << parts[p].triangles(0, t) + offset << " " << parts[p].triangles(1, t) + offset << " "
          << parts[p].triangles(2, t) + offset << "\n";
    }
    offset += static_cast<int>(parts[p].vertices.cols());
  }
  return out.str();
}

std::string object_urdf(const std::string& visual, const std::string& collision, const std::string& mass,
                        const std::string& origin = "0.01 0.02 0.03") {
  return "<?xml version=\"1.0\"?>\n<robot name=\"test_box\">\n <link name=\"_box\">\n"
         "  <inertial><origin xyz=\"" + origin + "\"/><mass value=\"" + mass + "\"/>"
         "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\n"
         "  <visual><origin xyz=\"0 0 0\"/><geometry><mesh filename=\"" + visual + "\"/></geometry></visual>\n"
         "  <collision><origin xyz=\"0 0 0\"/><geometry><mesh filename=\"" + collision + "\"/></geometry></collision>\n"
         " </link>\n</robot>\n";
}

}  // namespace

TEST_CASE("load_object: a YCB-style object URDF", "[geometry][object]") {
  ScratchDir dir("object");
  Isometry3 lift = Isometry3::Identity();
  lift.translation() = Vector3(0.0, 0.0, 0.05);
  const TriangleMesh box = shapes::box(Vector3(0.02, 0.03, 0.05)).transformed(lift);
  Isometry3 side = Isometry3::Identity();
  side.translation() = Vector3(0.0, 0.0, 0.025);
  const TriangleMesh lower = shapes::box(Vector3(0.02, 0.03, 0.025)).transformed(side);
  side.translation() = Vector3(0.0, 0.0, 0.075);
  const TriangleMesh upper = shapes::box(Vector3(0.02, 0.03, 0.025)).transformed(side);
  dir.write("textured.obj", to_obj({box}));
  dir.write("textured_vhacd.obj", to_obj({lower, upper}));
  const auto urdf = dir.write("box.urdf", object_urdf("textured.obj", "textured_vhacd.obj", "0.3"));

  const ObjectModel object = load_object(urdf.string());
  CHECK(object.name == "test_box");
  CHECK(object.mass == 0.3);
  CHECK(object.com_in_mesh.isApprox(Vector3(0.01, 0.02, 0.03)));
  // assimp reads vertices in single precision: compare to 1e-7 m.
  const auto near = [](const Vector3& a, const Vector3& b) { return (a - b).cwiseAbs().maxCoeff() < 1e-7; };
  CHECK(object.collision_parts.size() == 2);
  CHECK(object.collision_source == CollisionSource::ConvexDecompositionFile);
  // Stored in the COM frame: p_com = p_mesh - inertial origin (protocol 3.2).
  CHECK(near(object.visual_bounds(Frame::Com).min, Vector3(-0.03, -0.05, -0.03)));
  CHECK(near(object.visual_bounds(Frame::Mesh).min, Vector3(-0.02, -0.03, 0.0)));
  CHECK(near(object.collision_bounds(Frame::Mesh).max, Vector3(0.02, 0.03, 0.1)));
}

TEST_CASE("load_object: a bare mesh plus mass", "[geometry][object]") {
  ScratchDir dir("object");
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = Vector3(0.1, 0.0, 0.0);
  const auto closed = dir.write("block.obj", to_obj({shapes::box(Vector3(0.01, 0.02, 0.03)).transformed(pose)}));
  ObjectLoadOptions options;
  options.mass = 0.2;
  const ObjectModel block = load_object(closed.string(), options);
  CHECK((block.com_in_mesh - Vector3(0.1, 0.0, 0.0)).norm() < 1e-7);  // volume centroid
  CHECK(block.warnings.empty());
  CHECK(block.collision_source == CollisionSource::SinglePartFile);

  // An open mesh: COM at the box centre, with a warning.
  TriangleMesh open = shapes::box(Vector3(0.01, 0.02, 0.03));
  open.triangles.conservativeResize(3, 10);
  const auto open_file = dir.write("open.obj", to_obj({open}));
  const ObjectModel tray = load_object(open_file.string(), options);
  CHECK(tray.com_in_mesh.norm() < 1e-7);
  REQUIRE(tray.warnings.size() == 1);
  CHECK(tray.warnings[0].find("not closed") != std::string::npos);

  // A non-convex single mesh gets a HACD decomposition, and a warning says so.
  const ObjectModel mug = builtin_object("mug");
  const auto mug_file = dir.write("mug.obj", to_obj({mug.visual}));
  const ObjectModel loaded = load_object(mug_file.string(), options);
  CHECK(loaded.collision_source == CollisionSource::Hacd);
  CHECK(loaded.collision_parts.size() > 1);
  REQUIRE(loaded.warnings.size() == 1);
  CHECK(loaded.warnings[0].find("HACD") != std::string::npos);
}

TEST_CASE("load_object: bad input names the file, the field and the value", "[geometry][object]") {
  ScratchDir dir("object");
  dir.write("box.obj", to_obj({shapes::box(Vector3(0.01, 0.01, 0.01))}));
  CHECK_THROWS_WITH(load_object((dir.path / "nope.urdf").string()), Catch::Contains("nope.urdf: file not found"));
  const auto broken = dir.write("broken.urdf", "<robot name='x'><link name='a'>");
  CHECK_THROWS_WITH(load_object(broken.string()), Catch::Contains("broken.urdf: URDF parse error"));
  const auto zero_mass = dir.write("zero.urdf", object_urdf("box.obj", "box.obj", "0"));
  CHECK_THROWS_WITH(load_object(zero_mass.string()), Catch::Contains("zero.urdf") && Catch::Contains("mass") &&
                                                         Catch::Contains("got 0"));
  const auto missing_mesh = dir.write("missing.urdf", object_urdf("gone.obj", "box.obj", "1"));
  CHECK_THROWS_WITH(load_object(missing_mesh.string()), Catch::Contains("gone.obj: mesh file not found"));
  const auto package = dir.write("package.urdf", object_urdf("package://ycb/box.obj", "box.obj", "1"));
  CHECK_THROWS_WITH(load_object(package.string()), Catch::Contains("package://"));
  const auto nan_vertex = dir.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  ObjectLoadOptions options;
  options.mass = 1.0;
  CHECK_THROWS_AS(load_object(nan_vertex.string(), options), qdgrasp::Error);
  CHECK_THROWS_WITH(load_object((dir.path / "box.obj").string()), Catch::Contains("needs a mass > 0") &&
                                                                       Catch::Contains("got mass 0"));
  ObjectLoadOptions negative;
  negative.density = -1.0;
  CHECK_THROWS_WITH(load_object((dir.path / "box.obj").string(), negative), Catch::Contains("density must be >= 0"));
  options.scale = Vector3(1, 1, 0);
  CHECK_THROWS_WITH(load_object((dir.path / "box.obj").string(), options), Catch::Contains("scale must be > 0"));
}

TEST_CASE("load_object: a bare mesh without a mass takes one from its density, and says so", "[geometry][object]") {
  ScratchDir dir("density");
  // A closed 2 x 4 x 6 cm box (volume 4.8e-5 m^3) and the same box open (one face missing).
  const TriangleMesh box = shapes::box(Vector3(0.01, 0.02, 0.03));
  dir.write("box.obj", to_obj({box}));
  ObjectLoadOptions options;
  options.density = 1000.0;
  const ObjectModel closed = load_object((dir.path / "box.obj").string(), options);
  CHECK(closed.mass == Approx(0.048).epsilon(1e-6));  // the OBJ text rounds the vertices
  REQUIRE_FALSE(closed.warnings.empty());
  CHECK_THAT(closed.warnings.back(), Catch::Contains("kg from a density of 1000") && Catch::Contains("mesh's volume"));
  TriangleMesh open = box;
  open.triangles.conservativeResize(3, open.triangles.cols() - 1);
  dir.write("open.obj", to_obj({open}));
  const ObjectModel hull = load_object((dir.path / "open.obj").string(), options);
  CHECK(hull.mass == Approx(0.048).epsilon(1e-6));  // the convex hull's volume: the box's
  CHECK_THAT(hull.warnings.back(), Catch::Contains("convex hull's volume"));
  // A mass given wins over a density.
  options.mass = 0.3;
  CHECK(load_object((dir.path / "box.obj").string(), options).mass == 0.3);
}

TEST_CASE("load_object: extreme meshes are refused naming the file and the size (issue 18)",
          "[geometry][object][hostile]") {
  ScratchDir dir("extreme");
  ObjectLoadOptions options;
  options.mass = 0.1;
  const auto load = [&](const std::string& name, const TriangleMesh& mesh, const ObjectLoadOptions& o) {
    return load_object(dir.write(name, to_obj({mesh})).string(), o);
  };
  const TriangleMesh box = shapes::box(Vector3(0.025, 0.025, 0.04));
  const auto moved = [&](const Vector3& by, double scale = 1.0) {
    TriangleMesh m = box;
    m.vertices *= scale;
    m.vertices.colwise() += by;
    return m;
  };
  // Far from the file's origin: assimp's 32-bit floats put a 5 cm box on a 6 cm lattice at 10^6.
  CHECK_THROWS_WITH(load("far.obj", moved(Vector3(1e6, 0, 0)), options),
                    Catch::Contains("far.obj: the mesh is 0.0") && Catch::Contains("from the file's origin") &&
                        Catch::Contains("32-bit floats"));
  // 50 m away is still read to 4 micrometres: accepted, and centred on its COM.
  const ObjectModel fifty = load("fifty.obj", moved(Vector3(50, 0, 0)), options);
  CHECK(fifty.com_in_mesh.x() == Approx(50.0).epsilon(1e-6));
  CHECK(fifty.visual.is_closed());
  // Wrong units and absurd coordinates: beyond 10 m or below 1 mm on the longest side.
  CHECK_THROWS_WITH(load("mm.obj", moved(Vector3::Zero(), 1000.0), options),
                    Catch::Contains("mm.obj: the object is 50 x 50 x 80 m, larger than 10 m") && Catch::Contains("--units mm"));
  CHECK_THROWS_WITH(load("huge.obj", moved(Vector3::Zero(), 1e30), options),
                    Catch::Contains("huge.obj: the object is") && Catch::Contains("larger than 10 m"));
  CHECK_THROWS_WITH(load("tiny.obj", moved(Vector3::Zero(), 1e-5), options),
                    Catch::Contains("tiny.obj: the object is") && Catch::Contains("smaller than 0.001 m"));
  TriangleMesh one_far = box;  // a single stray vertex at 1e30 on an otherwise fine box
  one_far.vertices.conservativeResize(3, one_far.vertices.cols() + 1);
  one_far.vertices.col(one_far.vertices.cols() - 1) = Vector3(1e30, 0, 0);
  one_far.triangles.conservativeResize(3, one_far.triangles.cols() + 1);
  one_far.triangles.col(one_far.triangles.cols() - 1) = Eigen::Vector3i(0, 1, int(one_far.vertices.cols() - 1));
  CHECK_THROWS_WITH(load("stray.obj", one_far, options), Catch::Contains("stray.obj: the object is 1"));
  // Degenerate: collinear triangles only; a flat square without a mass (no volume for a density).
  const auto collinear = dir.write("line.obj", "v 0 0 0\nv 0.05 0 0\nv 0.1 0 0\nv 0.02 0 0\nf 1 2 3\nf 1 3 4\n");
  CHECK_THROWS_WITH(load_object(collinear.string(), options),
                    Catch::Contains("line.obj: mesh has no triangles (2 degenerate ones dropped"));
  const auto flat = dir.write("flat.obj", "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nf 1 2 3\nf 1 3 4\n");
  ObjectLoadOptions by_density;
  by_density.density = 500.0;
  CHECK_THROWS_WITH(load_object(flat.string(), by_density),
                    Catch::Contains("flat.obj: no mass given and the mesh encloses no volume"));
  // ... but with a mass a flat sheet is an object (open, COM at the box centre, said).
  const ObjectModel sheet = load_object(flat.string(), options);
  CHECK(!sheet.warnings.empty());
  // Non-manifold: two boxes sharing an edge are one object, decomposed into convex parts.
  TriangleMesh pair = box;
  pair.append(moved(Vector3(0.05, 0.05, 0.0)));
  const ObjectModel two = load("pair.obj", pair, options);
  CHECK(two.collision_parts.size() >= 2);
  // Negative inertia in an object URDF.
  dir.write("box.obj", to_obj({box}));
  std::string urdf = object_urdf("box.obj", "box.obj", "0.1");
  urdf.replace(urdf.find("ixx=\"1\""), 7, "ixx=\"-1\"");
  CHECK_THROWS_WITH(load_object(dir.write("neg.urdf", urdf).string()),
                    Catch::Contains("neg.urdf: link '_box' <inertial><inertia ixx> must be >= 0, got -1"));
  // Joints in a loop: refused before urdfdom, whose links would hold each other (a leak).
  std::string loop = object_urdf("box.obj", "box.obj", "0.1");
  loop.insert(loop.rfind("</robot>"), R"(<link name="p"/><link name="q"/>
    <joint name="pq" type="fixed"><parent link="p"/><child link="q"/></joint>
    <joint name="qp" type="fixed"><parent link="q"/><child link="p"/></joint>)");
  CHECK_THROWS_WITH(load_object(dir.write("loop.urdf", loop).string()),
                    Catch::Contains("loop.urdf: the joints form a loop at link 'p' (joint 'qp'"));
}
