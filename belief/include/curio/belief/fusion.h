// SPDX-License-Identifier: MIT
#pragma once

// Modal -> amodal translation (private -> assumed) and fusion of assumed and verified beliefs into
// merged ones (seed 002 §2.6: "the system can completely trust a certain agent (typically a
// tutor) so that the merged belief contains all information from the verified belief and only
// uses the assumed belief to fill the information gaps ... A more complex solution ... involves
// merging probability distributions over feature values").

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "curio/belief/belief.h"

namespace curio::belief {

/// The (learned or configured) mapping from modal symbols to amodal ones, per feature. A modal
/// feature/value without an entry maps to itself; a value mapped to "" is dropped (e.g. the
/// recogniser's "unknown" has no amodal counterpart) and its mass is renormalised away.
struct SymbolMapping {
  std::map<std::string, std::string> features;  // modal feature -> amodal feature.
  /// (amodal feature, modal value) -> amodal value.
  std::map<std::pair<std::string, std::string>, std::string> values;
  /// Modal features that stay private (not translated), e.g. raw "hsl".
  std::vector<std::string> private_only;

  /// Translates private content to amodal content; values mapping to the same amodal value
  /// add up; each distribution is renormalised to its original mass.
  Content Translate(const Content& modal) const;
};

/// Parses {"features": {"vis-colour": "colour"}, "values": {"colour": {"vis:blue": "blue"}},
/// "private_only": ["hsl"]}.
Result<SymbolMapping> SymbolMappingFromJson(const json::Json& j, const Location& where);
json::OrderedJson ToJson(const SymbolMapping& m);

enum class FusionPolicy {
  kTrustTutor,     // verified values override; assumed fills the features the tutor left out.
  kProbabilistic,  // product of opinions: p(v) ∝ p_assumed(v) · p_tutor(v), see FuseFeature.
};
std::string_view FusionPolicyName(FusionPolicy p);

struct FusionOptions {
  FusionPolicy policy = FusionPolicy::kTrustTutor;
  /// kProbabilistic: probability that the tutor's value is right. The tutor's distribution is
  /// mixed with a uniform one over the union of values: p_tutor = r·verified + (1-r)/|V|, so a
  /// tutor statement sharpens but never zeroes out the robot's own evidence. In (0, 1].
  double tutor_reliability = 0.95;
  Status Validate() const;
};

/// Fuses one feature (both distributions non-empty). Trust-the-tutor returns `verified`.
Distribution FuseFeature(const FusionOptions& options, const Distribution& assumed,
                         const Distribution& verified);

/// Builds a merged belief (no id yet) from the assumed belief (may be null) and the verified
/// beliefs about the same entity (may be empty, not both), folding the verified ones in order
/// with FuseFeature, and records per-feature provenance in `feature_sources`. Frame, presence and
/// existence come from the assumed belief when present (the robot's perception of the entity).
Result<Belief> Merge(const FusionOptions& options, const Belief* assumed,
                     const std::vector<const Belief*>& verified);

}  // namespace curio::belief
