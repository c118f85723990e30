// SPDX-License-Identifier: MIT
#include "curio/belief/graph.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/breadth_first_search.hpp>
#include <fmt/format.h>

#include "curio/core/file.h"

extern char** environ;

namespace curio::belief {

std::string_view EdgeKindName(EdgeKind k) {
  return k == EdgeKind::kDerived ? "derived" : "binding";
}

struct BeliefGraph::Impl {
  struct EdgeProps {
    EdgeKind kind = EdgeKind::kDerived;
    double probability = 1.0;
  };
  using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::bidirectionalS, GraphNode,
                                      EdgeProps>;
  Graph g;
  std::map<std::string, Graph::vertex_descriptor> index;
};

BeliefGraph::BeliefGraph(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BeliefGraph::BeliefGraph(BeliefGraph&&) noexcept = default;
BeliefGraph& BeliefGraph::operator=(BeliefGraph&&) noexcept = default;
BeliefGraph::~BeliefGraph() = default;

namespace {

std::string Label(const Belief& b) {
  std::string s = b.id;
  if (b.category == Category::kAttributed && !b.status.attributed_to.empty())
    s += fmt::format(" ({})", b.status.attributed_to.front());
  for (const auto& [f, d] : b.content) {
    auto top = TopValue(d);
    if (!top) continue;
    bool referring = std::find(b.referring_features.begin(), b.referring_features.end(), f) !=
                     b.referring_features.end();
    std::string tag;
    if (b.category == Category::kAttributed) tag = referring ? " [ref]" : " [asserted]";
    s += fmt::format("\n{}: {} {:.2f}{}", f, top->first, top->second, tag);
  }
  if (b.presence != Presence::kVisible) s += fmt::format("\n({})", PresenceName(b.presence));
  return s;
}

}  // namespace

BeliefGraph BeliefGraph::FromStore(const BeliefStore& store) {
  auto impl = std::make_unique<Impl>();
  for (const Belief* b : store.All()) {
    auto v = boost::add_vertex(GraphNode{b->id, b->category, b->entity, Label(*b)}, impl->g);
    impl->index[b->id] = v;
  }
  std::set<std::pair<std::string, std::string>> derived;
  for (const Belief* b : store.All()) {
    for (const std::string& a : b->ancestors) derived.insert({a, b->id});
    for (const std::string& o : b->offspring) derived.insert({b->id, o});
  }
  for (const auto& [from, to] : derived) {
    auto f = impl->index.find(from);
    auto t = impl->index.find(to);
    if (f == impl->index.end() || t == impl->index.end()) continue;
    boost::add_edge(f->second, t->second, Impl::EdgeProps{EdgeKind::kDerived, 1.0}, impl->g);
  }
  for (const BindingRecord& r : store.bindings()) {
    auto f = impl->index.find(r.attributed);
    if (f == impl->index.end()) continue;
    for (const auto& [entity, p] : r.candidates) {
      const Belief* target = store.Get(entity, Category::kPrivate);
      if (target == nullptr) target = store.Get(entity, Category::kAssumed);
      if (target == nullptr) target = store.Get(entity, Category::kMerged);
      if (target == nullptr) continue;
      boost::add_edge(f->second, impl->index.at(target->id),
                      Impl::EdgeProps{EdgeKind::kBinding, p}, impl->g);
    }
  }
  return BeliefGraph(std::move(impl));
}

std::size_t BeliefGraph::num_nodes() const { return boost::num_vertices(impl_->g); }
std::size_t BeliefGraph::num_edges() const { return boost::num_edges(impl_->g); }

std::vector<GraphNode> BeliefGraph::Nodes() const {
  std::vector<GraphNode> out;
  for (auto [it, end] = boost::vertices(impl_->g); it != end; ++it) out.push_back(impl_->g[*it]);
  return out;
}

std::vector<GraphEdge> BeliefGraph::Edges() const {
  std::vector<GraphEdge> out;
  for (auto [it, end] = boost::edges(impl_->g); it != end; ++it) {
    const auto& p = impl_->g[*it];
    out.push_back({impl_->g[boost::source(*it, impl_->g)].id,
                   impl_->g[boost::target(*it, impl_->g)].id, p.kind, p.probability});
  }
  std::sort(out.begin(), out.end(), [](const GraphEdge& x, const GraphEdge& y) {
    if (x.kind != y.kind) return x.kind < y.kind;
    if (x.from != y.from) return x.from < y.from;
    return x.to < y.to;
  });
  return out;
}

std::vector<std::string> BeliefGraph::Descendants(const std::string& id) const {
  auto it = impl_->index.find(id);
  if (it == impl_->index.end()) return {};
  std::vector<boost::default_color_type> colours(num_nodes(), boost::white_color);
  std::vector<std::string> out;
  struct Visitor : boost::default_bfs_visitor {
    std::vector<std::string>* out;
    Impl::Graph::vertex_descriptor root;
    void discover_vertex(Impl::Graph::vertex_descriptor v, const Impl::Graph& g) const {
      if (v != root) out->push_back(g[v].id);
    }
  } visitor;
  visitor.out = &out;
  visitor.root = it->second;
  boost::breadth_first_search(
      impl_->g, it->second,
      boost::visitor(visitor).color_map(boost::make_iterator_property_map(
          colours.begin(), boost::get(boost::vertex_index, impl_->g))));
  std::sort(out.begin(), out.end());
  return out;
}

json::OrderedJson BeliefGraph::ToJson() const {
  json::OrderedJson j;
  j["schema"] = "curio.belief-graph";
  j["schema_version"] = 1;
  json::OrderedJson nodes = json::OrderedJson::array();
  for (const GraphNode& n : Nodes())
    nodes.push_back({{"id", n.id},
                     {"category", std::string(CategoryName(n.category))},
                     {"entity", n.entity},
                     {"label", n.label}});
  j["nodes"] = nodes;
  json::OrderedJson edges = json::OrderedJson::array();
  for (const GraphEdge& e : Edges())
    edges.push_back({{"from", e.from},
                     {"to", e.to},
                     {"kind", std::string(EdgeKindName(e.kind))},
                     {"probability", e.probability}});
  j["edges"] = edges;
  return j;
}

namespace {

std::string DotEscape(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

// One look per category: shape, fill colour and border style.
const char* Style(Category c) {
  switch (c) {
    case Category::kPrivate: return "shape=box, style=\"filled\", fillcolor=\"#cfe2f3\"";
    case Category::kAssumed: return "shape=box, style=\"filled,dashed\", fillcolor=\"#d9ead3\"";
    case Category::kAttributed:
      return "shape=note, style=\"filled\", fillcolor=\"#fff2cc\"";
    case Category::kVerified:
      return "shape=box, style=\"filled,rounded\", fillcolor=\"#fce5cd\"";
    case Category::kMerged:
      return "shape=box, style=\"filled,bold\", peripheries=2, fillcolor=\"#ead1dc\"";
  }
  return "";
}

}  // namespace

std::string BeliefGraph::ToDot() const {
  std::string out = "digraph beliefs {\n  rankdir=LR;\n  node [fontname=\"Helvetica\", "
                    "fontsize=10];\n  edge [fontname=\"Helvetica\", fontsize=9];\n";
  std::map<std::string, std::vector<GraphNode>> by_entity;
  for (const GraphNode& n : Nodes()) by_entity[n.entity].push_back(n);
  int cluster = 0;
  for (const auto& [entity, nodes] : by_entity) {
    const bool boxed = !entity.empty();
    std::string indent = boxed ? "    " : "  ";
    if (boxed)
      out += fmt::format("  subgraph cluster_{} {{\n    label=\"entity {}\"; style=dotted;\n",
                         cluster++, DotEscape(entity));
    for (const GraphNode& n : nodes)
      out += fmt::format("{}\"{}\" [label=\"{}\\n<{}>\", {}];\n", indent, DotEscape(n.id),
                         DotEscape(n.label), CategoryName(n.category), Style(n.category));
    if (boxed) out += "  }\n";
  }
  for (const GraphEdge& e : Edges()) {
    if (e.kind == EdgeKind::kDerived) {
      out += fmt::format("  \"{}\" -> \"{}\" [label=\"p={:.2f}\"];\n", DotEscape(e.from),
                         DotEscape(e.to), e.probability);
    } else {
      out += fmt::format(
          "  \"{}\" -> \"{}\" [label=\"P(ref)={:.2f}\", style=dashed, color=\"#cc0000\", "
          "fontcolor=\"#cc0000\"];\n",
          DotEscape(e.from), DotEscape(e.to), e.probability);
    }
  }
  out += "}\n";
  return out;
}

std::string FindDot() {
  auto executable = [](const std::string& p) {
    return !p.empty() && ::access(p.c_str(), X_OK) == 0;
  };
  if (const char* env = std::getenv("CURIO_DOT"); env != nullptr) {
    return executable(env) ? std::string(env) : std::string();
  }
#ifdef CURIO_DOT_EXECUTABLE
  if (executable(CURIO_DOT_EXECUTABLE)) return CURIO_DOT_EXECUTABLE;
#endif
  if (const char* path = std::getenv("PATH"); path != nullptr) {
    std::string_view rest(path);
    while (!rest.empty()) {
      auto colon = rest.find(':');
      std::string dir(rest.substr(0, colon));
      if (!dir.empty() && executable(dir + "/dot")) return dir + "/dot";
      if (colon == std::string_view::npos) break;
      rest.remove_prefix(colon + 1);
    }
  }
  return "";
}

Status RenderSvg(const std::string& dot_text, const std::string& svg_path) {
  const std::string dot = FindDot();
  if (dot.empty())
    return Unsupported("graphviz `dot` is not installed; export DOT and render it elsewhere");
  namespace fs = std::filesystem;
  const fs::path target(svg_path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string in = (dir / (target.filename().string() + ".dot.tmp")).string();
  const std::string out = (dir / (target.filename().string() + ".svg.tmp")).string();
  CURIO_RETURN_IF_ERROR(WriteFileAtomically(in, dot_text));
  std::vector<std::string> args = {dot, "-Tsvg", in, "-o", out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int rc = ::posix_spawn(&pid, dot.c_str(), nullptr, nullptr, argv.data(), environ);
  int status = 0;
  if (rc == 0 && ::waitpid(pid, &status, 0) < 0) rc = errno;
  std::error_code ec;
  fs::remove(in, ec);
  if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    fs::remove(out, ec);
    return IoError(fmt::format("{} -Tsvg failed (spawn {}, exit status {}) writing {}", dot, rc,
                               status, svg_path));
  }
  CURIO_ASSIGN_OR_RETURN(std::string svg, ReadFile(out));
  fs::remove(out, ec);
  return WriteFileAtomically(svg_path, svg);
}

}  // namespace curio::belief
