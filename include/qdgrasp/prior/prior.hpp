// qdgrasp/prior/prior.hpp: the genome -> grasp mappers of the paper (Section III-A, Fig. 2) as a
// runtime plug-in, and the per-object scene they query.
//
// A Prior turns a genome in [-1, 1]^k into a Grasp: the gripper base pose in the object's COM
// frame plus its closing strategy. Prior::map() (public, non-virtual) checks the genome, clips it
// to [-1, 1] (as the seed clips CMA-MAE solutions for evaluation), decodes the closing genes
// (genome.hpp: gene joints, then the synergy gene) and calls the protected do_map() with the
// method genes. A new prior overrides name(), method_gene_count() and do_map() (see
// examples/custom_prior.cpp).
//
// PriorScene: the immutable per-object data priors share (surface samples S_c with normals, the
// ray-cast BVH, the contact-point-finder box). Priors and scenes are immutable; map() is const and
// thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "qdgrasp/common/rng.hpp"
#include "qdgrasp/geometry/object_model.hpp"
#include "qdgrasp/geometry/ray_cast.hpp"
#include "qdgrasp/geometry/surface_samples.hpp"
#include "qdgrasp/gripper/gripper.hpp"

namespace qdgrasp::prior {

using geometry::Isometry3;
using geometry::Vector3;

/// The contact-point-finder box P_f ranges over, and with it the S_c count rule.
enum class FinderBox {
  /// The seed's (protocol 4.2, 14.5): the collision AABB as pybullet reports it at load time
  /// (the parts' bounds + 4 mm of margins) in the *mesh* frame, used as if it were in the COM
  /// frame, so it is offset by the COM from where the object sits; |S_c| = int(10,000 x
  /// sqrt(|max|^2 + |min|^2)) of that box (protocol 3.3, 14.7). The seed's reference sets S_G
  /// were built with it.
  Seed,
  /// The object's visual box where it sits (COM frame); |S_c| = floor(10,000 x its diagonal).
  /// Both rules depend only on the object's shape, not on where its mesh frame is.
  Object,
};
/// Where a contact point's normal comes from.
enum class ContactNormals {
  /// The seed's (protocol 3.4): the winding normal of the nearest triangle of the collision mesh
  /// (its V-HACD parts in file order; can be a hull face inside the object).
  Seed,
  /// The winding normal of the visual triangle the sample was drawn on (the true surface normal).
  Surface,
};
[[nodiscard]] inline const char* to_string(FinderBox b) { return b == FinderBox::Seed ? "seed" : "object"; }
[[nodiscard]] inline const char* to_string(ContactNormals n) { return n == ContactNormals::Seed ? "seed" : "surface"; }

struct PriorSceneOptions {
  FinderBox finder_box = FinderBox::Seed;
  ContactNormals normals = ContactNormals::Seed;
  /// S_c given instead of drawn, COM frame (3 x N): e.g. the seed's own set, written by the
  /// oracle's --dump-scene and read by io::read_seed_scene. Normals follow `normals` (Surface
  /// needs drawn samples and is refused here).
  Eigen::Matrix3Xd contact_points;
  /// An explicit finder box in COM-frame coordinates (e.g. the seed's, from the same dump),
  /// instead of the one `finder_box` computes.
  std::optional<geometry::Aabb> finder_box_override;
  /// The raw prior's radius range L (protocol 4.1), instead of the gripper's open box + the
  /// finder box's side (e.g. the seed's own L from the same dump, which takes the gripper's
  /// side from pybullet's link boxes with their margins).
  std::optional<double> search_cube_side;
};

/// The seed's finder box for an object (FinderBox::Seed): see above.
[[nodiscard]] inline geometry::Aabb seed_finder_box(const geometry::ObjectModel& object) {
  constexpr double kPybulletAabbMargin = 0.004;  // measured: the seed's box minus the parts' bounds, every object
  const geometry::Aabb box = object.collision_bounds(geometry::Frame::Mesh);
  return {box.min.array() - kPybulletAabbMargin, box.max.array() + kPybulletAabbMargin};
}

/// The object side of every prior.
class PriorScene {
 public:
  /// At most this many contact samples (S_c, 56 bytes each with its normal and index).
  static constexpr double kMaxContactSamples = 1e7;
  /// S_c drawn from the object's visual mesh with the count rule of `options.finder_box`, from
  /// Rng::stream(seed, "contact-points"), or taken from options.contact_points.
  PriorScene(std::shared_ptr<const geometry::ObjectModel> object, std::uint64_t seed, PriorSceneOptions options = {})
      : object_(std::move(object)), options_(std::move(options)) {
    QDGRASP_THROW_UNLESS(object_ != nullptr, "PriorScene: no object");
    const bool seed_box = options_.finder_box == FinderBox::Seed;
    const geometry::Aabb seed_box_mesh = seed_finder_box(*object_);
    finder_box_ = options_.finder_box_override ? *options_.finder_box_override
                  : seed_box                   ? seed_box_mesh  // mesh-frame numbers used as COM-frame ones
                                               : object_->visual_bounds(geometry::Frame::Com);
    if (options_.contact_points.cols() > 0) {
      QDGRASP_THROW_UNLESS(options_.normals == ContactNormals::Seed, "PriorScene: given contact points need the seed's "
                           "normal rule (contact_normals: seed); surface normals come from drawn samples");
      contacts_ = std::make_shared<const geometry::SurfaceSamples>(
          options_.contact_points, geometry::nearest_triangle_normals(options_.contact_points, object_->collision_parts));
    } else {
      // The seed's count (protocol 3.3) grows with the mesh frame's distance from the object.
      const double wanted = seed_box ? 10'000.0 * std::sqrt(seed_box_mesh.max.squaredNorm() + seed_box_mesh.min.squaredNorm())
                                     : 10'000.0 * object_->visual.bounds().diagonal();
      QDGRASP_THROW_UNLESS(wanted <= kMaxContactSamples, object_->source, ": the contact-sample rule (10,000 per metre of ",
                           seed_box ? "the mesh frame's box corners, the seed's" : "box diagonal", ") asks for ", wanted,
                           " samples, more than ", kMaxContactSamples,
                           seed_box ? " (the mesh's origin is far from the object: finder_box: object, or move the origin)" : "");
      const std::size_t count = seed_box ? std::size_t(wanted) : geometry::default_sample_count(object_->visual);
      Rng rng = Rng::stream(seed, "contact-points");
      geometry::SurfaceSamples drawn(object_->visual, std::max<std::size_t>(count, 1), rng);
      contacts_ = std::make_shared<const geometry::SurfaceSamples>(
          options_.normals == ContactNormals::Surface
              ? std::move(drawn)
              : drawn.with_normals(geometry::nearest_triangle_normals(drawn.points(), object_->collision_parts)));
    }
    surface_ = std::make_shared<const geometry::TriangleBvh>(object_->visual);
  }

  [[nodiscard]] const geometry::ObjectModel& object() const noexcept { return *object_; }
  [[nodiscard]] const PriorSceneOptions& options() const noexcept { return options_; }
  [[nodiscard]] const geometry::SurfaceSamples& contacts() const noexcept { return *contacts_; }
  [[nodiscard]] const geometry::TriangleBvh& surface() const noexcept { return *surface_; }
  /// The contact-point-finder box (protocol 6.1), COM-frame coordinates: see FinderBox.
  [[nodiscard]] const geometry::Aabb& finder_box() const noexcept { return finder_box_; }
  /// L of the raw prior for `gripper`: options().search_cube_side, or RawPrior::search_cube_side
  /// of the gripper and the finder box.
  [[nodiscard]] double search_cube_side(const gripper::Gripper& gripper) const;

 private:
  std::shared_ptr<const geometry::ObjectModel> object_;
  PriorSceneOptions options_;
  std::shared_ptr<const geometry::SurfaceSamples> contacts_;
  std::shared_ptr<const geometry::TriangleBvh> surface_;
  geometry::Aabb finder_box_;
};

struct JointValue {
  int q_index = -1;
  double value = 0.0;
};

/// A gripper pose and closing strategy, with what the evaluator and plots need to know.
struct Grasp {
  Isometry3 base_pose = Isometry3::Identity();  // COM frame
  int synergy = 0;                              // index into the description's synergies
  std::vector<JointValue> initial_joints;       // gene-driven start values (Barrett spread)
  // Diagnostics (NaN / empty where a prior does not use them).
  Vector3 finder_point = Vector3::Constant(std::numeric_limits<double>::quiet_NaN());  // P_f
  Vector3 contact = Vector3::Constant(std::numeric_limits<double>::quiet_NaN());  // target c
  Vector3 normal = Vector3::Constant(std::numeric_limits<double>::quiet_NaN());   // n at c
  double nu = std::numeric_limits<double>::quiet_NaN();     // approach angle to n
  double d = std::numeric_limits<double>::quiet_NaN();      // standoff gene value
  double xi = std::numeric_limits<double>::quiet_NaN();     // azimuth about n
  double omega = std::numeric_limits<double>::quiet_NaN();  // roll (antipodal: tau)
  std::optional<Vector3> second_contact;                    // antipodal
  std::optional<Vector3> second_normal;
};

/// Why a genome gives no grasp (e.g. no antipodal partner within reach): data, not an error.
struct Invalid {
  std::string reason;
};

using PriorResult = std::variant<Grasp, Invalid>;

[[nodiscard]] inline bool is_valid(const PriorResult& r) noexcept { return std::holds_alternative<Grasp>(r); }

class Prior {
 public:
  virtual ~Prior() = default;

  [[nodiscard]] virtual std::string name() const = 0;

  /// Method genes plus the gripper's closing genes (protocol 5).
  [[nodiscard]] std::size_t genome_size(const gripper::Gripper& gripper) const {
    return method_gene_count() + gripper.closing_genes();
  }

  /// Validates and decodes, then calls do_map. Throws qdgrasp::InvalidArgument for a genome of
  /// the wrong size or with non-finite genes, or a gripper the prior cannot serve.
  [[nodiscard]] PriorResult map(const Eigen::Ref<const Eigen::VectorXd>& genome, const PriorScene& scene,
                                const gripper::Gripper& gripper) const;

  /// The genes the prior itself reads (the genome's first ones; the closing genes follow).
  [[nodiscard]] std::size_t method_genes() const { return method_gene_count(); }
  /// Whether map() can serve this gripper (false where it would throw, e.g. the antipodal prior
  /// and a hand without max_opening).
  [[nodiscard]] bool serves(const gripper::Gripper& gripper) const;

 protected:
  [[nodiscard]] virtual std::size_t method_gene_count() const = 0;
  /// Throws when the gripper lacks what the prior needs (default: nothing needed).
  virtual void check_gripper(const gripper::Gripper& /*gripper*/) const {}
  /// `genes`: the method genes, clipped to [-1, 1]. Fill base_pose and diagnostics; synergy
  /// and initial_joints are set by map().
  [[nodiscard]] virtual PriorResult do_map(std::span<const double> genes, const PriorScene& scene,
                                           const gripper::Gripper& gripper) const = 0;
};

/// contact (nu in [0, pi], the paper's minimal prior) and approach (nu in [0, pi/4], Eq. 1-2):
/// genes x_f, y_f, z_f (contact-point finder), nu, d, xi, omega (protocol 5, 6.1-6.3).
class ContactPrior : public Prior {
 public:
  static ContactPrior contact() { return ContactPrior("contact", std::acos(-1.0)); }
  static ContactPrior approach() { return ContactPrior("approach", std::acos(-1.0) / 4.0); }
  ContactPrior(std::string name, double max_nu);

  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] double max_nu() const noexcept { return max_nu_; }

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return 7; }
  [[nodiscard]] PriorResult do_map(std::span<const double> genes, const PriorScene& scene,
                                   const gripper::Gripper& gripper) const override;

 private:
  std::string name_;
  double max_nu_;
};

/// antipodal (two-finger hands, Eq. 3-4): genes x_f, y_f, z_f, tau. The second contact is where
/// the ray from c along -n1 leaves the object (exact ray cast); valid iff angle(n1, -n2) <= pi/6
/// (nu_t) and the width fits the hand's max_opening (protocol 6.5, with its bugs fixed).
class AntipodalPrior : public Prior {
 public:
  explicit AntipodalPrior(double max_normal_angle = std::acos(-1.0) / 6.0) : max_angle_(max_normal_angle) {}
  [[nodiscard]] std::string name() const override { return "antipodal"; }

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return 4; }
  void check_gripper(const gripper::Gripper& gripper) const override;
  [[nodiscard]] PriorResult do_map(std::span<const double> genes, const PriorScene& scene,
                                   const gripper::Gripper& gripper) const override;

 private:
  double max_angle_;
};

/// raw: spherical position (r, phi, theta) around the COM and Euler angles, q = Rz(gamma)
/// Ry(beta) Rx(alpha) (protocol 6.6; ME_scs / ME_rand / CMA-MAE without a prefix). r spans
/// [0, L], L = the gripper's cube side + the object's cube side (protocol 4.1).
class RawPrior : public Prior {
 public:
  [[nodiscard]] std::string name() const override { return "raw"; }
  /// L of protocol 4.1 for a gripper and an object.
  [[nodiscard]] static double search_cube_side(const gripper::Gripper& gripper, const geometry::ObjectModel& object);
  /// The same for a given object box: the prior uses its scene's finder box (with the seed's box,
  /// the seed's L).
  [[nodiscard]] static double search_cube_side(const gripper::Gripper& gripper, const geometry::Aabb& object_box);

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return 6; }
  [[nodiscard]] PriorResult do_map(std::span<const double> genes, const PriorScene& scene,
                                   const gripper::Gripper& gripper) const override;
};

/// Several priors in one genome space (qdgrasp's mixture_explore, docs/qd-core.md "Explore"):
/// gene 0 picks the component (K equal intervals of [-1, 1]), the next genes are that
/// component's method genes (one with fewer genes ignores the rest), then the gripper's closing
/// genes as for every prior. One genome space lets one archive, one set of variation operators
/// and one dataset hold the grasps of every component; a mutation of gene 0 moves a grasp to
/// another component's mapping.
class MixturePrior : public Prior {
 public:
  /// Throws when empty. Every component must serve the grippers the mixture is used with.
  explicit MixturePrior(std::vector<std::shared_ptr<const Prior>> components);

  /// "mixture(contact,approach,antipodal)".
  [[nodiscard]] std::string name() const override;
  [[nodiscard]] std::size_t component_count() const noexcept { return components_.size(); }
  [[nodiscard]] const Prior& component(std::size_t k) const { return *components_.at(k); }
  /// The component gene 0 selects: floor((g + 1) / 2 * K), the top end in the last one.
  [[nodiscard]] static std::size_t component_of(double gene0, std::size_t count);
  /// A gene 0 in component k's interval, at fraction u in [0, 1) of it.
  [[nodiscard]] static double selector_gene(std::size_t k, std::size_t count, double u);

 protected:
  [[nodiscard]] std::size_t method_gene_count() const override { return 1 + genes_; }
  void check_gripper(const gripper::Gripper& gripper) const override;
  [[nodiscard]] PriorResult do_map(std::span<const double> genes, const PriorScene& scene,
                                   const gripper::Gripper& gripper) const override;

 private:
  std::vector<std::shared_ptr<const Prior>> components_;
  std::size_t genes_ = 0;  // the most method genes of a component
};

}  // namespace qdgrasp::prior
