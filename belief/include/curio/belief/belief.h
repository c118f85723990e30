// SPDX-License-Identifier: MIT
#pragma once

// The belief model of George (seed 002 §2.6; SYSTEM.md "Data structures"): a belief holds
// indexical information about one entity — who holds it (epistemic status), where and when
// (frame), what (content: one distribution over values per feature) and where it came from
// (history). Five categories: private, assumed, attributed, verified, merged.

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "curio/core/json.h"
#include "curio/core/result.h"

namespace curio::belief {

/// The five belief categories of §2.6.
enum class Category {
  kPrivate,     // the robot's modal percepts (features, recognition posteriors, gains).
  kAssumed,     // amodal symbols translated from a private belief.
  kAttributed,  // what another agent said: referring part + asserted part.
  kVerified,    // the acknowledged referring information after reference resolution.
  kMerged,      // fused amodal knowledge (assumed + verified) for motivation and planning.
};
inline constexpr Category kAllCategories[] = {Category::kPrivate, Category::kAssumed,
                                              Category::kAttributed, Category::kVerified,
                                              Category::kMerged};
std::string_view CategoryName(Category c);  // "private", "assumed", ...
std::optional<Category> ParseCategory(std::string_view name);

/// Whose belief it is (George's PrivateEpistemicStatus / Attributed... / SharedEpistemicStatus).
enum class Holder { kPrivate, kAttributed, kShared };
std::string_view HolderName(Holder h);  // "private", "attributed", "shared"
std::optional<Holder> ParseHolder(std::string_view name);

struct EpistemicStatus {
  Holder holder = Holder::kPrivate;
  std::string agent = "robot";              // the holder (private, attributed).
  std::vector<std::string> attributed_to;   // attributed: the agents the content is ascribed to.
  std::vector<std::string> common_ground;   // shared: the agents that share it.
  friend bool operator==(const EpistemicStatus&, const EpistemicStatus&) = default;
};

/// Spatio-temporal frame: time interval [begin_s, end_s], place, existence probability in [0,1].
struct Frame {
  double begin_s = 0.0;
  double end_s = 0.0;
  std::string place;
  double existence_probability = 1.0;
  friend bool operator==(const Frame&, const Frame&) = default;
};

/// Whether the entity is in view (George's `presence` feature).
enum class Presence { kVisible, kWasVisible, kRemoved };
std::string_view PresenceName(Presence p);  // "visible", "was-visible", "removed"
std::optional<Presence> ParsePresence(std::string_view name);

/// A distribution over the values of one feature (value -> probability), sorted by value name so
/// that output is deterministic. Probabilities are in [0,1]; they sum to 1 unless the producer
/// left mass unassigned (then the rest is "none of these").
using Distribution = std::map<std::string, double>;
/// Content: feature -> distribution (George's CondIndependentDistribs).
using Content = std::map<std::string, Distribution>;

/// The most probable value of `d` (ties: the smallest name) and its probability; nullopt if empty.
std::optional<std::pair<std::string, double>> TopValue(const Distribution& d);
/// Sum of the probabilities.
double Mass(const Distribution& d);

/// The type of beliefs that carry the concept learners' introspection (not propagated).
inline constexpr std::string_view kModelStatusType = "ModelStatus";
inline constexpr std::string_view kVisualObjectType = "VisualObject";

struct Belief {
  std::string id;                              // unique in a store, e.g. "private-1".
  std::string entity;                          // the entity it is about ("" = unresolved).
  std::string type = std::string(kVisualObjectType);
  Category category = Category::kPrivate;
  EpistemicStatus status;
  Frame frame;
  Presence presence = Presence::kVisible;
  Content content;
  /// Attributed beliefs: the features forming the referring part; the others are asserted.
  std::vector<std::string> referring_features;
  /// Merged beliefs: feature -> ids of the beliefs its value came from.
  std::map<std::string, std::vector<std::string>> feature_sources;
  /// Private and model-status beliefs: information gain per concept -> value (kde introspection;
  /// for an object, the gain of learning each value from it; for a model, of a new sample).
  std::map<std::string, std::map<std::string, double>> gains;
  /// Private beliefs: modal feature vectors (e.g. median HSL), plain numbers.
  std::map<std::string, std::vector<double>> features;
  std::vector<std::string> ancestors;  // ids this belief was derived from.
  std::vector<std::string> offspring;  // ids derived from it.

  /// The asserted features of an attributed belief (content keys not in referring_features).
  std::vector<std::string> AssertedFeatures() const;
  friend bool operator==(const Belief&, const Belief&) = default;
};

std::ostream& operator<<(std::ostream& os, const Belief& b);

/// JSON rendering (docs/formats.md "## belief"). Keys appear in a fixed order.
json::OrderedJson ToJson(const Belief& b);
/// Parses one belief; errors name `where.file` and the field path (e.g. `beliefs[2].frame`).
Result<Belief> BeliefFromJson(const json::Json& j, const Location& where);

/// Checks a belief's invariants: non-empty id, probabilities in [0,1] with mass <= 1 (+1e-9),
/// existence probability in [0,1], begin_s <= end_s, referring features present in content.
Status ValidateBelief(const Belief& b, const Location& where = {});

}  // namespace curio::belief
