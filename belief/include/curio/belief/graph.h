// SPDX-License-Identifier: MIT
#pragma once

// The belief graph: beliefs as vertices; provenance edges (ancestor -> offspring, from the
// beliefs' history) and binding edges (attributed belief -> each candidate entity's percept,
// labelled with P(referent = entity)). Exports: versioned JSON (docs/formats.md "## belief"),
// Graphviz DOT with one style per category, and SVG rendered by `dot` when it is installed.
// The graph itself is a Boost.Graph adjacency_list, kept private (BeliefGraph::Impl).

#include <memory>
#include <string>
#include <vector>

#include "curio/belief/store.h"
#include "curio/core/json.h"

namespace curio::belief {

enum class EdgeKind { kDerived, kBinding };
std::string_view EdgeKindName(EdgeKind k);  // "derived", "binding"

struct GraphNode {
  std::string id;
  Category category = Category::kPrivate;
  std::string entity;
  std::string label;  // e.g. "private-1\ncolour: vis:blue 0.93".
};

struct GraphEdge {
  std::string from, to;
  EdgeKind kind = EdgeKind::kDerived;
  double probability = 1.0;  // derived: 1; binding: P(referent = the target's entity).
};

class BeliefGraph {
 public:
  /// Builds the graph of a store snapshot. Binding edges go to the candidate entity's private
  /// belief (else its assumed, else its merged belief); candidates without a belief are skipped.
  static BeliefGraph FromStore(const BeliefStore& store);
  BeliefGraph(BeliefGraph&&) noexcept;
  BeliefGraph& operator=(BeliefGraph&&) noexcept;
  ~BeliefGraph();

  std::vector<GraphNode> Nodes() const;  // in vertex order (belief id order).
  std::vector<GraphEdge> Edges() const;  // derived edges first, then binding, each sorted.
  std::size_t num_nodes() const;
  std::size_t num_edges() const;
  /// Ids of the beliefs reachable from `id` along edges (descendants), sorted; uses a Boost
  /// breadth-first search.
  std::vector<std::string> Descendants(const std::string& id) const;

  /// {"schema": "curio.belief-graph", "schema_version": 1, "nodes": [...], "edges": [...]}.
  json::OrderedJson ToJson() const;
  /// Graphviz DOT; categories drawn with distinct shapes/colours, edges labelled with
  /// probabilities, one cluster per entity.
  std::string ToDot() const;

 private:
  struct Impl;
  explicit BeliefGraph(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The `dot` program to use: $CURIO_DOT if set, else the one found at configure time, else "dot"
/// on PATH; "" if none is executable.
std::string FindDot();
/// Renders DOT text to SVG with `dot -Tsvg`, writing `svg_path` atomically. Unsupported when dot
/// is not installed; IoError when it fails.
Status RenderSvg(const std::string& dot_text, const std::string& svg_path);

}  // namespace curio::belief
