// qdgrasp's own mesh processing, guided (no reader process, no file): vertices and triangles
// decoded from the bytes go through what a user's mesh goes through once read. The checks and
// clean-up of a file's part (mesh_from_arrays), the object model (size, closedness, centre of
// mass, a mass from a density through the convex hull, HACD on parts that are not convex, the
// COM frame), the prior's scene (contact samples, their normals, the surface BVH), contact-prior
// poses of a few genomes, and FCL's overlap test of the built-in hand at them; one input in
// sixteen also builds the Bullet scene and simulates one grasp.
//
// Bytes: [flags] [vertex count] then vertices (three int16 each, x 4 micrometres: +-13 cm; or with flag 0x01
// three raw doubles: NaN, 1e300, ...), then triangles (three bytes each, indices modulo the
// vertex count, or with flag 0x02 the raw byte, out of range too), the last 8 bytes genes.
#include <cstring>

#include "fuzz_support.hpp"
#include "qdgrasp/eval/bullet_evaluator.hpp"
#include "qdgrasp/eval/collision_check.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/gripper/gripper.hpp"
#include "qdgrasp/prior/prior.hpp"

namespace {

template <typename T>
T take(const std::uint8_t*& at, const std::uint8_t* end) {
  T v{};
  if (at + sizeof(T) <= end) {
    std::memcpy(&v, at, sizeof(T));
    at += sizeof(T);
  } else {
    at = end;
  }
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  if (size < 2) return 0;
  static const auto hand = std::make_shared<const gripper::Gripper>(gripper::load_gripper_preset("builtin:parallel"));
  const std::uint8_t flags = data[0];
  const int n = 3 + data[1] % 61;
  const std::uint8_t* at = data + 2;
  const std::uint8_t* end = data + size;
  Eigen::Matrix3Xd vertices(3, n);
  for (int v = 0; v < n; ++v) {
    for (int k = 0; k < 3; ++k) {
      vertices(k, v) = (flags & 0x01) ? take<double>(at, end) : 4e-6 * double(take<std::int16_t>(at, end));
    }
  }
  const std::size_t genes_bytes = 8;
  const std::size_t left = std::size_t(end - at) > genes_bytes ? std::size_t(end - at) - genes_bytes : 0;
  Eigen::Matrix3Xi triangles(3, Eigen::Index(left / 3));
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::uint8_t b = *at++;
      triangles(k, t) = (flags & 0x02) ? int(b) - 4 : int(b % n);
    }
  }
  Eigen::VectorXd genome(int(prior::ContactPrior::contact().genome_size(*hand)));
  for (Eigen::Index g = 0; g < genome.size(); ++g) {
    genome[g] = at < end ? double(*at++) / 127.5 - 1.0 : 0.0;
  }
  fuzz::expect_clear_errors([&] {
    geometry::ObjectLoadOptions options;
    if (flags & 0x04) options.density = 500.0;
    else options.mass = 0.1;
    const geometry::LoadedMesh mesh = geometry::mesh_from_arrays("fuzzed", vertices, triangles);
    const auto object = std::make_shared<const geometry::ObjectModel>(geometry::object_from_meshes("fuzzed", mesh, mesh, options));
    prior::PriorSceneOptions scene_options;
    scene_options.finder_box = (flags & 0x08) ? prior::FinderBox::Seed : prior::FinderBox::Object;
    const prior::PriorScene scene(object, 1, scene_options);
    eval::CollisionChecker checker(std::make_shared<const eval::CollisionModel>(hand->hand, *object));
    const prior::ContactPrior contact = prior::ContactPrior::contact();
    const prior::PriorResult result = contact.map(genome, scene, *hand);
    if (const auto* grasp = std::get_if<prior::Grasp>(&result)) {
      (void)checker.check(grasp->base_pose, hand->open_configuration());
      if ((flags & 0xf0) == 0xf0) {
        const eval::BulletEvaluator bullet(hand, object);
        (void)bullet.evaluate({result, 0});
      }
    }
  });
  return 0;
}
