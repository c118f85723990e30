// SPDX-License-Identifier: MIT
#pragma once

// Glue between the belief store and the binders (seed 002 §2.7, Fig. 6c): the perceived scene is
// built from the assumed beliefs of the entities in view, the referring expression from the
// referring part of an attributed belief, and the outcome is written back with
// BeliefStore::Resolve (which creates the verified belief and re-merges).

#include <map>
#include <string>
#include <vector>

#include "curio/belief/binder.h"
#include "curio/belief/store.h"

namespace curio::belief {

/// The scene of the visible entities: one object per assumed belief (id = entity), posteriors
/// restricted to `features` (feature -> its values; values outside the vocabulary are dropped).
/// Beliefs that are was-visible or removed are left out, unless `include_absent`.
Scene SceneFromBeliefs(const BeliefStore& store,
                       const std::map<std::string, std::vector<std::string>>& features,
                       bool include_absent = false);

/// The referring expression of an attributed belief: for each referring feature, its most
/// probable value. InvalidArgument when the belief is not attributed or has no referring part.
Result<ReferringExpression> ExpressionFromAttributed(const Belief& attributed);

/// Resolves the attributed belief `attributed_id` against the visible scene with `binder` and
/// records the result in the store (a referent only when the outcome is kResolved).
Result<BindingResult> ResolveReference(BeliefStore& store, const Binder& binder,
                                       const std::string& attributed_id,
                                       const std::map<std::string, std::vector<std::string>>&
                                           features);

}  // namespace curio::belief
