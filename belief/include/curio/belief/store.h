// SPDX-License-Identifier: MIT
#pragma once

// The belief store: George's Binder working memory (seed 002 §2.6, §3.1). Components add,
// update and delete beliefs; subscribers receive a change event for each, filtered by category
// and/or type. Changes propagate private -> assumed -> merged and attributed -> verified ->
// merged, so merging is repeated whenever an assumed belief changes or attributed information
// is verified.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "curio/belief/belief.h"
#include "curio/belief/fusion.h"

namespace curio::belief {

enum class ChangeKind { kAdded, kUpdated, kDeleted };
std::string_view ChangeKindName(ChangeKind k);

struct ChangeEvent {
  ChangeKind kind = ChangeKind::kAdded;
  std::string id;
  Category category = Category::kPrivate;
  std::string type;
  std::uint64_t sequence = 0;  // store-wide, increasing.
};

/// Which events a subscriber wants; unset members match everything.
struct EventFilter {
  std::optional<Category> category;
  std::optional<std::string> type;
  bool Matches(const ChangeEvent& e) const;
};

/// The outcome of resolving an attributed belief's reference (kept for the belief graph).
struct BindingRecord {
  std::string attributed;                              // attributed belief id.
  std::vector<std::pair<std::string, double>> candidates;  // entity, P(referent = entity).
  std::string referent;                                // chosen entity ("" = none).
  bool ambiguous = false;
  friend bool operator==(const BindingRecord&, const BindingRecord&) = default;
};

struct StoreOptions {
  bool propagate = true;  // derive assumed / verified / merged beliefs automatically.
  SymbolMapping mapping;  // private -> assumed translation.
  FusionOptions fusion;
  std::string robot = "robot";  // the robot's agent name (common ground with the tutor).
  Status Validate() const;
};

/// Single-threaded working memory; listeners run synchronously, in subscription order, after the
/// change (and before derived changes it triggers). A listener may read the store but must not
/// modify it (modifications from a listener are rejected with FailedPrecondition).
class BeliefStore {
 public:
  using Listener = std::function<void(const ChangeEvent&, const BeliefStore&)>;
  using SubscriptionId = std::uint64_t;

  explicit BeliefStore(StoreOptions options = {});
  static Result<BeliefStore> Create(StoreOptions options);

  /// Adds a belief. An empty id gets "<category>-<n>". InvalidArgument for a duplicate id or an
  /// invalid belief (ValidateBelief). Returns the id. Derived beliefs follow (propagation).
  Result<std::string> Add(Belief belief);
  /// Replaces the belief with the same id; NotFound if absent; category may not change.
  Status Update(Belief belief);
  /// Deletes a belief and (propagation on) the beliefs derived only from it; history links of
  /// the remaining beliefs are kept as they were (they record provenance, not liveness).
  Status Delete(const std::string& id);

  /// Marks every belief about `entity` as no longer in view (was-visible, or removed when
  /// `removed`), extending the frame to `time_s`; nothing is dropped. NotFound for an unknown
  /// entity.
  Status MarkLeftScene(const std::string& entity, double time_s, bool removed = false);

  /// Records the result of reference resolution for an attributed belief: sets its entity to the
  /// referent and (propagation on) creates/updates the verified belief with its referring part,
  /// common ground between the robot and the attributed agents, then re-merges. With an empty
  /// referent only the record is kept (ambiguous or no referent: nothing is verified).
  Status Resolve(const std::string& attributed_id, const BindingRecord& binding);

  const Belief* Find(const std::string& id) const;
  /// Beliefs in id order (deterministic), optionally filtered.
  std::vector<const Belief*> All() const;
  std::vector<const Belief*> OfCategory(Category c) const;
  std::vector<const Belief*> AboutEntity(const std::string& entity) const;
  /// The belief of category `c` about `entity` (first by id), or null.
  const Belief* Get(const std::string& entity, Category c) const;
  const std::vector<BindingRecord>& bindings() const { return bindings_; }
  const StoreOptions& options() const { return options_; }
  std::size_t size() const { return beliefs_.size(); }

  SubscriptionId Subscribe(EventFilter filter, Listener listener);
  void Unsubscribe(SubscriptionId id);

  /// The whole store as JSON: {"schema":"curio.beliefs","schema_version":1,"beliefs":[...],
  /// "bindings":[...]} (docs/formats.md "## belief").
  json::OrderedJson Snapshot() const;
  /// Loads a snapshot without propagation (beliefs are taken as they are). Errors are located in
  /// `file` with field paths.
  static Result<BeliefStore> FromSnapshot(const json::Json& j, const std::string& file,
                                          StoreOptions options = {});

 private:
  Status Insert(Belief belief, ChangeKind kind);
  void Emit(ChangeKind kind, const Belief& b);
  Status PropagateFrom(const Belief& b);
  Status DeriveAssumed(const Belief& priv);
  Status DeriveVerified(const Belief& attributed);
  Status Remerge(const std::string& entity);
  std::string NextId(Category c);
  void Link(const std::string& ancestor, const std::string& offspring);

  StoreOptions options_;
  std::map<std::string, Belief> beliefs_;
  std::vector<BindingRecord> bindings_;
  std::map<Category, std::uint64_t> counters_;
  std::vector<std::pair<SubscriptionId, std::pair<EventFilter, Listener>>> listeners_;
  SubscriptionId next_subscription_ = 1;
  std::uint64_t sequence_ = 0;
  int notifying_ = 0;
};

}  // namespace curio::belief
