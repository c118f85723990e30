// SPDX-License-Identifier: MIT
#include <fmt/format.h>

#include "curio/abduction/abduce.h"

namespace curio::abduction {
namespace {
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}
}  // namespace

std::string ProofToDot(const Proof& proof, const std::string& graph_name) {
  std::string out = fmt::format("digraph \"{}\" {{\n  rankdir=BT;\n  node [fontsize=10];\n",
                                Escape(graph_name));
  for (std::size_t i = 0; i < proof.nodes.size(); ++i) {
    const ProofNode& n = proof.nodes[i];
    std::string shape = n.parent < 0 ? "box" : "ellipse";
    std::string style;
    std::string label = Escape(n.literal.ToString());
    switch (n.fate) {
      case ProofNode::Fate::kAssumed:
        label += fmt::format("\\nassumed ${:.4g}", n.cost);
        style = ", style=filled, fillcolor=lightyellow";
        break;
      case ProofNode::Fate::kAsserted:
        label += fmt::format("\\nopen assertion ${:.4g}", n.cost);
        style = ", color=red, fontcolor=red";
        break;
      case ProofNode::Fate::kProved:
        label += "\\nproved";
        style = ", style=filled, fillcolor=palegreen";
        break;
      case ProofNode::Fate::kBackchained:
        label += fmt::format("\\n${:.4g}", n.cost);
        break;
      case ProofNode::Fate::kFactored:
        label += fmt::format("\\nfactored ${:.4g}", n.cost);
        style = ", style=dashed";
        break;
    }
    out += fmt::format("  n{} [shape={}, label=\"{}\"{}];\n", i, shape, label, style);
  }
  for (std::size_t i = 0; i < proof.nodes.size(); ++i) {
    const ProofNode& n = proof.nodes[i];
    if (n.parent >= 0) {
      const ProofNode& parent = proof.nodes[static_cast<std::size_t>(n.parent)];
      out += fmt::format("  n{} -> n{} [label=\"{}\"];\n", i, n.parent, Escape(parent.rule));
    }
    if (n.merged_into >= 0)
      out += fmt::format("  n{} -> n{} [style=dashed, arrowhead=none, label=\"=\"];\n", i,
                         n.merged_into);
  }
  return out + "}\n";
}

}  // namespace curio::abduction
