// The search's methods by name and their priors (include/qdgrasp/pipeline/grasp_search.hpp):
// the paper's names (protocol 10), then qdgrasp's own explore methods.
#include "qdgrasp/pipeline/grasp_search.hpp"

#include <string>
#include <vector>

namespace qdgrasp::pipeline {

namespace {

std::vector<Method> build_methods() {
  std::vector<Method> out;
  const std::pair<const char*, PriorKind> priors[] = {
      {"contact", PriorKind::Contact}, {"approach", PriorKind::Approach}, {"antipodal", PriorKind::Antipodal}};
  for (const auto& [name, kind] : priors) out.push_back({std::string(name) + "_rand", kind, Algorithm::Random});
  out.push_back({"me_rand", PriorKind::Raw, Algorithm::MapElitesUniform});
  out.push_back({"me_scs", PriorKind::Raw, Algorithm::MapElitesScs});
  for (const auto& [name, kind] : priors) {
    if (kind != PriorKind::Antipodal) out.push_back({std::string(name) + "_me_rand", kind, Algorithm::MapElitesUniform});
    out.push_back({std::string(name) + "_me_scs", kind, Algorithm::MapElitesScs});
  }
  out.push_back({"cma_mae", PriorKind::Raw, Algorithm::CmaMae});
  out.push_back({"contact_cma_mae", PriorKind::Contact, Algorithm::CmaMae});
  out.push_back({"approach_cma_mae", PriorKind::Approach, Algorithm::CmaMae});
  out.push_back({"cma_me", PriorKind::Raw, Algorithm::CmaMe});
  out.push_back({"contact_cma_me", PriorKind::Contact, Algorithm::CmaMe});
  out.push_back({"approach_cma_me", PriorKind::Approach, Algorithm::CmaMe});
  // qdgrasp's own (docs/qd-core.md "Explore"), after the paper's.
  for (const auto& [name, kind] : priors) out.push_back({std::string(name) + "_explore", kind, Algorithm::Explore});
  out.push_back({"mixture_explore", PriorKind::Mixture, Algorithm::Explore});
  return out;
}

}  // namespace

const std::vector<Method>& methods() {
  static const std::vector<Method> list = build_methods();
  return list;
}

Method parse_method(const std::string& name) {
  std::string known;
  for (const Method& m : methods()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InvalidArgument("method: unknown method '" + name + "' (known: " + known + ")");
}

std::unique_ptr<prior::Prior> make_prior(PriorKind kind) {
  switch (kind) {
    case PriorKind::Contact: return std::make_unique<prior::ContactPrior>(prior::ContactPrior::contact());
    case PriorKind::Approach: return std::make_unique<prior::ContactPrior>(prior::ContactPrior::approach());
    case PriorKind::Antipodal: return std::make_unique<prior::AntipodalPrior>();
    case PriorKind::Raw: return std::make_unique<prior::RawPrior>();
    case PriorKind::Mixture:
      return std::make_unique<prior::MixturePrior>(std::vector<std::shared_ptr<const prior::Prior>>{
          make_prior(PriorKind::Contact), make_prior(PriorKind::Approach), make_prior(PriorKind::Antipodal)});
  }
  throw InvalidArgument("make_prior: unknown prior kind");
}

std::unique_ptr<prior::Prior> make_prior(PriorKind kind, const gripper::Gripper& gripper) {
  if (kind != PriorKind::Mixture) return make_prior(kind);
  std::vector<std::shared_ptr<const prior::Prior>> components;
  for (const PriorKind k : {PriorKind::Contact, PriorKind::Approach, PriorKind::Antipodal}) {
    std::shared_ptr<const prior::Prior> c = make_prior(k);
    if (c->serves(gripper)) components.push_back(std::move(c));
  }
  return std::make_unique<prior::MixturePrior>(std::move(components));
}

const char* to_string(PriorKind kind) {
  switch (kind) {
    case PriorKind::Contact: return "contact";
    case PriorKind::Approach: return "approach";
    case PriorKind::Antipodal: return "antipodal";
    case PriorKind::Raw: return "raw";
    case PriorKind::Mixture: return "mixture";
  }
  return "?";
}

}  // namespace qdgrasp::pipeline
