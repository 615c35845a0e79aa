#include "quadlasso/io/msh_convert.h"

#include <algorithm>
#include <map>
#include <unordered_map>

#include <fmt/format.h>

#include "quadlasso/core/classify.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

namespace quadlasso {

namespace {

// Node tags to handles: a dense table when tags are compact, a hash map otherwise.
class TagIndex {
 public:
  void reserve(std::size_t count, std::size_t max_tag) {
    dense_ = max_tag <= 4 * count + 1024;
    if (dense_) table_.assign(max_tag + 1, Node());
    else map_.reserve(count);
  }
  void set(std::size_t tag, Node v) {
    if (dense_) table_[tag] = v;
    else map_[tag] = v;
  }
  Node get(std::size_t tag) const {
    if (dense_) return tag < table_.size() ? table_[tag] : Node();
    auto it = map_.find(tag);
    return it == map_.end() ? Node() : it->second;
  }

 private:
  bool dense_ = true;
  std::vector<Node> table_;
  std::unordered_map<std::size_t, Node> map_;
};

std::string count_phrase(std::size_t n, const std::string& what) {
  return fmt::format("{} {}{}", n, what, n == 1 ? "" : "s");
}

void refuse_unsupported_elements(const MshFile& f, const std::string& source) {
  std::map<int, std::size_t> count;
  for (const MshElementBlock& b : f.element_blocks) count[b.type] += b.tags.size();
  std::vector<std::string> others;
  for (auto& [type, n] : count) {
    if (type == msh_quad || type == msh_line || type == msh_point) continue;
    others.push_back(count_phrase(n, msh_element_name(type)));
  }
  const std::size_t quads = count.count(msh_quad) ? count[msh_quad] : 0;
  if (!others.empty()) {
    std::string list;
    for (std::size_t i = 0; i < others.size(); ++i) list += (i ? ", " : "") + others[i];
    throw TopologyError(fmt::format("{} is not an all-quad surface mesh: it has {} besides {} (make an all-quad mesh "
                                    "with `quadlasso mesh MODEL.geo`, or in Gmsh set Mesh.RecombineAll=1 and "
                                    "Mesh.RecombinationAlgorithm=3)",
                                    source, list, count_phrase(quads, "4-node quadrangle")));
  }
  if (quads == 0) {
    const std::size_t lines = count.count(msh_line) ? count[msh_line] : 0;
    throw TopologyError(fmt::format("{} has no quadrangles ({}): with Mesh.SaveAll=0 Gmsh saves only the elements of "
                                    "physical groups, so put the surfaces in a Physical Surface",
                                    source, count_phrase(lines, "line element")));
  }
}

// What each view of the file is over: its nodes' coordinates or its elements' nodes.
std::vector<MshViewBasis> bases_of(const MshFile& f) {
  std::vector<MshViewBasis> out;
  if (f.views.empty()) return out;
  std::unordered_map<std::size_t, std::pair<const MshNodeBlock*, std::size_t>> node_at;
  std::unordered_map<std::size_t, std::pair<const MshElementBlock*, std::size_t>> element_at;
  bool nodes = false, elements = false;
  for (const MshView& v : f.views) (v.kind == MshView::Kind::node_data ? nodes : elements) = true;
  if (nodes)
    for (const MshNodeBlock& b : f.node_blocks)
      for (std::size_t i = 0; i < b.tags.size(); ++i) node_at.emplace(b.tags[i], std::make_pair(&b, i));
  if (elements)
    for (const MshElementBlock& b : f.element_blocks)
      for (std::size_t i = 0; i < b.tags.size(); ++i) element_at.emplace(b.tags[i], std::make_pair(&b, i));
  for (const MshView& v : f.views) {
    MshViewBasis basis;
    basis.known = true;
    if (v.kind == MshView::Kind::node_data) {
      basis.node_xyz.reserve(3 * v.tags.size());
      for (std::size_t t : v.tags) {
        const auto& [b, i] = node_at.at(t);  // the reader checked every tag
        basis.node_xyz.insert(basis.node_xyz.end(), b->xyz.begin() + static_cast<std::ptrdiff_t>(3 * i),
                              b->xyz.begin() + static_cast<std::ptrdiff_t>(3 * i + 3));
      }
    } else {
      for (std::size_t t : v.tags) {
        const auto& [b, i] = element_at.at(t);
        const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b->type));
        basis.element_nodes.insert(basis.element_nodes.end(), b->nodes.begin() + static_cast<std::ptrdiff_t>(per * i),
                                   b->nodes.begin() + static_cast<std::ptrdiff_t>(per * i + per));
      }
    }
    out.push_back(std::move(basis));
  }
  return out;
}

// The nodes and elements of a file content by tag, to check views against.
struct FileIndex {
  std::unordered_map<std::size_t, const double*> xyz;
  std::unordered_map<std::size_t, std::pair<const MshElementBlock*, std::size_t>> element;
  explicit FileIndex(const MshFile& f) {
    for (const MshNodeBlock& b : f.node_blocks)
      for (std::size_t i = 0; i < b.tags.size(); ++i) xyz.emplace(b.tags[i], &b.xyz[3 * i]);
    for (const MshElementBlock& b : f.element_blocks)
      for (std::size_t i = 0; i < b.tags.size(); ++i) element.emplace(b.tags[i], std::make_pair(&b, i));
  }
};

// Why view `v` cannot be written over the file content indexed by `f` (empty when it can).
std::string view_mismatch(const FileIndex& f, const MshView& v, const MshViewBasis* basis) {
  const std::string name = fmt::format("view \"{}\" ({})", v.name(), v.section());
  if (v.kind == MshView::Kind::node_data) {
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      const auto it = f.xyz.find(v.tags[i]);
      if (it == f.xyz.end()) return fmt::format("{} is left out: its node {} is no longer in the mesh", name, v.tags[i]);
      if (basis && basis->known && basis->node_xyz.size() == 3 * v.tags.size() &&
          !std::equal(it->second, it->second + 3, basis->node_xyz.begin() + static_cast<std::ptrdiff_t>(3 * i)))
        return fmt::format("{} is left out: its node {} has moved", name, v.tags[i]);
    }
    return {};
  }
  const auto& at = f.element;
  std::size_t offset = 0;
  for (std::size_t i = 0; i < v.tags.size(); ++i) {
    const auto it = at.find(v.tags[i]);
    if (it == at.end()) return fmt::format("{} is left out: its element {} is no longer in the mesh", name, v.tags[i]);
    const auto& [b, k] = it->second;
    const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b->type));
    if (v.kind == MshView::Kind::element_node_data && i < v.nodes_per_element.size() &&
        static_cast<std::size_t>(v.nodes_per_element[i]) != per)
      return fmt::format("{} is left out: its element {} now has {} nodes", name, v.tags[i], per);
    if (basis && basis->known) {
      if (offset + per > basis->element_nodes.size() ||
          !std::equal(b->nodes.begin() + static_cast<std::ptrdiff_t>(per * k),
                      b->nodes.begin() + static_cast<std::ptrdiff_t>(per * k + per),
                      basis->element_nodes.begin() + static_cast<std::ptrdiff_t>(offset)))
        return fmt::format("{} is left out: its element {} has changed", name, v.tags[i]);
    }
    offset += per;
  }
  return {};
}

}  // namespace

MshDocument to_document(MshFile file, const std::string& source) {
  refuse_unsupported_elements(file, source);
  MshDocument doc;
  doc.source = source;
  doc.view_basis = bases_of(file);
  doc.views = std::move(file.views);
  doc.raw_sections = std::move(file.raw_sections);
  file.views.clear();
  file.raw_sections.clear();
  QuadMesh& m = doc.mesh;
  const bool unclassified = file.from_msh22();

  // Nodes, in file order.
  std::size_t count = 0, max_tag = 0;
  for (const MshNodeBlock& b : file.node_blocks) {
    count += b.tags.size();
    for (std::size_t t : b.tags) max_tag = std::max(max_tag, t);
  }
  TagIndex index;
  index.reserve(count, max_tag);
  for (const MshNodeBlock& b : file.node_blocks) {
    if (b.parametric && b.dim > 0) doc.parametric_entities.insert({b.dim, b.tag});
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      NodeClass c;
      if (!unclassified) {
        c.dim = b.dim <= 0 ? GeomDim::point : b.dim == 1 ? GeomDim::curve : GeomDim::surface;
        c.entity = b.tag;
        if (b.parametric && b.dim == 1) c.u = b.uvw[i];
      }
      const Vec3 p(b.xyz[3 * i], b.xyz[3 * i + 1], b.xyz[3 * i + 2]);
      index.set(b.tags[i], m.add_node(p, b.tags[i], c));
    }
  }
  // Model topology.
  for (const MshEntity& e : file.entities) {
    if (e.dim == 0) m.add_model_point(e.tag);
    if (e.dim == 1 && !unclassified) {
      std::vector<int> pts;
      for (int p : e.bounding) pts.push_back(std::abs(p));
      m.set_curve_points(e.tag, pts);
    }
  }
  // Elements.
  std::size_t max_element = 0;
  // A file may split the elements of one type on one entity over several blocks. The document
  // keeps one entry per (dim, entity, type), where it first appears, and one verbatim block per
  // key: to_msh writes each key's elements once, as one block.
  std::map<std::array<int, 3>, std::size_t> verbatim_of;
  for (MshElementBlock& b : file.element_blocks) {
    const std::array<int, 3> key{b.dim, b.tag, b.type};
    const auto [verbatim, first] = verbatim_of.emplace(key, doc.verbatim_blocks.size());
    if (first) doc.block_order.push_back(key);
    const int per = msh_nodes_per_element(b.type);
    for (std::size_t t : b.tags) max_element = std::max(max_element, t);
    if (b.type == msh_quad) {
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        std::array<Node, 4> c;
        for (int k = 0; k < 4; ++k) c[static_cast<std::size_t>(k)] = index.get(b.nodes[i * 4 + static_cast<std::size_t>(k)]);
        m.add_quad(c, b.tag, b.tags[i]);
      }
    } else if (b.type == msh_line) {
      for (std::size_t i = 0; i < b.tags.size(); ++i)
        m.add_line(index.get(b.nodes[2 * i]), index.get(b.nodes[2 * i + 1]), b.tag, b.tags[i]);
    } else {
      (void)per;
      if (first) {
        doc.verbatim_blocks.push_back(std::move(b));
      } else {
        MshElementBlock& v = doc.verbatim_blocks[verbatim->second];
        v.tags.insert(v.tags.end(), b.tags.begin(), b.tags.end());
        v.nodes.insert(v.nodes.end(), b.nodes.begin(), b.nodes.end());
      }
    }
  }
  // Gmsh's full-quad subdivision leaves the line elements of embedded curves whole.
  std::size_t next_element = max_element + 1;
  const LineRepair repair = split_lines_along_quad_edges(m, next_element);
  m.raw_set_high_water(max_tag, next_element - 1);
  if (repair.lines_split) {
    doc.nodes_put_on_curves = repair.nodes_on_curves;
    std::string curves;
    for (int c : repair.curves) curves += (curves.empty() ? "" : ", ") + std::to_string(c);
    doc.warnings.push_back(fmt::format("{}: {} line element{} of curve{} {} {} not quad edges (Gmsh's full-quad "
                                       "subdivision leaves the lines of embedded curves whole): split at the {} node{} "
                                       "between their ends, now on the curve ({} line elements added)",
                                       source, repair.lines_split, repair.lines_split == 1 ? "" : "s",
                                       repair.curves.size() == 1 ? "" : "s", curves, repair.lines_split == 1 ? "was" : "were",
                                       repair.nodes_on_curves.size(), repair.nodes_on_curves.size() == 1 ? "" : "s",
                                       repair.lines_added));
  }

  if (unclassified) {
    // msh 2.2: nodes of point elements are model points, nodes of line elements lie on their
    // curve; where curves meet, or a curve ends, the node is a model point.
    for (const MshElementBlock& b : doc.verbatim_blocks)
      if (b.type == msh_point)
        for (std::size_t t : b.nodes) {
          NodeClass c;
          c.dim = GeomDim::point;
          c.entity = b.tag;
          m.raw_set_class(index.get(t), c);
        }
    std::map<std::uint32_t, std::map<int, int>> curve_degree;  // node -> curve -> line count
    for (std::size_t i = 0; i < m.line_capacity(); ++i) {
      const Line l(static_cast<std::uint32_t>(i));
      for (Node v : m.line_nodes(l)) ++curve_degree[v.idx()][m.curve(l)];
    }
    int max_point = 0;
    for (const MshEntity& e : file.entities)
      if (e.dim == 0) max_point = std::max(max_point, e.tag);
    std::map<int, std::set<int>> ends;
    for (auto& [vi, curves] : curve_degree) {
      const Node v(vi);
      const bool end = curves.size() > 1 || curves.begin()->second != 2;
      if (m.classification(v).dim == GeomDim::point) {
        for (auto& [c, n] : curves) ends[c].insert(m.classification(v).entity);
        continue;
      }
      NodeClass c;
      if (end) {
        c.dim = GeomDim::point;
        c.entity = ++max_point;
        m.add_model_point(c.entity);
        for (auto& [cv, n] : curves) ends[cv].insert(c.entity);
      } else {
        c.dim = GeomDim::curve;
        c.entity = curves.begin()->first;
      }
      m.raw_set_class(v, c);
    }
    for (auto& [c, pts] : ends) m.set_curve_points(c, {pts.begin(), pts.end()});
  }

  // Periodic nodes keep their counterpart: they never move or vanish.
  for (const MshPeriodic& p : file.periodic)
    for (std::size_t t : p.nodes) {
      const Node v = index.get(t);
      if (v.is_valid()) m.set_fixed(v);
    }

  doc.build_problems = m.finalize();
  // Boundary or interface nodes that the file left on a surface get a curve (2.2 files whose
  // curves have no physical group, and files written by other tools).
  bool needs_classification = false;
  for (std::size_t i = 0; i < m.node_capacity() && !needs_classification; ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    needs_classification = m.classification(v).dim == GeomDim::surface && m.is_boundary(v);
  }
  if (needs_classification || unclassified) {
    const ClassifyResult r = derive_classification(m);
    if (!unclassified && (r.curves_added || r.points_added))
      doc.warnings.push_back(fmt::format("{}: {} boundary nodes were not classified on a curve; derived {} curves and "
                                         "{} points from the mesh",
                                         source, r.curves_added + r.points_added, r.curves_added, r.points_added));
  }

  file.node_blocks.clear();
  file.element_blocks.clear();
  doc.header = std::move(file);
  return doc;
}

MshFile to_msh(const MshDocument& doc, std::vector<std::string>* left_out, bool with_pass_through) {
  const QuadMesh& m = doc.mesh;
  MshFile f = doc.header;
  f.node_blocks.clear();
  f.element_blocks.clear();
  f.views.clear();
  f.raw_sections.clear();
  if (f.from_msh22()) {
    // Written as 4.1 the entities need their classification: the derived entities are used.
    f.version_major = 4;
    f.version_minor = 1;
  }

  // Nodes per entity.
  std::map<std::pair<int, int>, std::vector<Node>> nodes_of;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (m.is_deleted(v)) continue;
    const NodeClass& c = m.classification(v);
    nodes_of[{static_cast<int>(c.dim), c.entity}].push_back(v);
  }
  // Entities the file did not list (derived classification) are added.
  std::set<std::pair<int, int>> listed;
  for (const MshEntity& e : f.entities) listed.insert({e.dim, e.tag});
  for (auto& [key, nodes] : nodes_of) {
    if (listed.count(key)) continue;
    MshEntity e;
    e.dim = key.first;
    e.tag = key.second;
    Eigen::AlignedBox3d box;
    for (Node v : nodes) box.extend(m.position(v));
    e.box = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
    if (e.dim == 1) {
      auto it = m.curve_points().find(e.tag);
      if (it != m.curve_points().end()) e.bounding = it->second;
    }
    f.entities.push_back(e);
    listed.insert(key);
  }
  std::stable_sort(f.entities.begin(), f.entities.end(),
                   [](const MshEntity& a, const MshEntity& b) { return a.dim < b.dim; });

  auto by_tag = [&](auto& items) {
    auto tag_of = [&](auto h) { return m.tag(h); };
    if (!std::is_sorted(items.begin(), items.end(), [&](auto a, auto b) { return tag_of(a) < tag_of(b); }))
      std::sort(items.begin(), items.end(), [&](auto a, auto b) { return tag_of(a) < tag_of(b); });
  };
  for (const MshEntity& e : f.entities) {
    auto it = nodes_of.find({e.dim, e.tag});
    if (it == nodes_of.end()) continue;
    std::vector<Node>& nodes = it->second;
    by_tag(nodes);
    MshNodeBlock b;
    b.dim = e.dim;
    b.tag = e.tag;
    b.parametric = doc.parametric_entities.count({e.dim, e.tag}) > 0 && e.dim == 1;
    if (b.parametric)
      for (Node v : nodes) b.parametric &= !std::isnan(m.classification(v).u);
    b.tags.reserve(nodes.size());
    b.xyz.reserve(3 * nodes.size());
    for (Node v : nodes) {
      b.tags.push_back(m.tag(v));
      const Vec3& p = m.position(v);
      b.xyz.insert(b.xyz.end(), {p.x(), p.y(), p.z()});
      if (b.parametric) b.uvw.push_back(m.classification(v).u);
    }
    f.node_blocks.push_back(std::move(b));
  }

  // Elements: quads per surface, lines per curve, the rest as read.
  std::map<int, std::vector<Quad>> quads_of;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q)) quads_of[m.surface(q)].push_back(q);
  }
  std::map<int, std::vector<Line>> lines_of;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(l)) lines_of[m.curve(l)].push_back(l);
  }
  std::vector<std::array<int, 3>> order = doc.block_order;
  std::set<std::array<int, 3>> in_order(order.begin(), order.end());
  for (auto& [s, qs] : quads_of)
    if (!in_order.count({2, s, msh_quad})) order.push_back({2, s, msh_quad});
  for (auto& [c, ls] : lines_of)
    if (!in_order.count({1, c, msh_line})) order.push_back({1, c, msh_line});
  for (const auto& key : order) {
    MshElementBlock b;
    b.dim = key[0];
    b.tag = key[1];
    b.type = key[2];
    if (b.type == msh_quad) {
      auto it = quads_of.find(b.tag);
      if (it == quads_of.end()) continue;
      by_tag(it->second);
      for (Quad q : it->second) {
        b.tags.push_back(m.tag(q));
        for (Node v : m.file_corners(q)) b.nodes.push_back(m.tag(v));
      }
    } else if (b.type == msh_line) {
      auto it = lines_of.find(b.tag);
      if (it == lines_of.end()) continue;
      by_tag(it->second);
      for (Line l : it->second) {
        b.tags.push_back(m.tag(l));
        for (Node v : m.line_nodes(l)) b.nodes.push_back(m.tag(v));
      }
    } else {
      for (const MshElementBlock& v : doc.verbatim_blocks)
        if (v.dim == b.dim && v.tag == b.tag && v.type == b.type) b = v;
    }
    if (!b.tags.empty()) f.element_blocks.push_back(std::move(b));
  }
  if (!with_pass_through) return f;
  f.raw_sections = doc.raw_sections;
  if (doc.views.empty()) return f;
  // Views over a part of the mesh that has changed are left out; raw sections that came before
  // one go before the next view written.
  std::vector<int> new_index(doc.views.size() + 1, 0);
  const FileIndex index(f);
  for (std::size_t i = 0; i < doc.views.size(); ++i) {
    new_index[i] = static_cast<int>(f.views.size());
    const MshViewBasis* basis = i < doc.view_basis.size() ? &doc.view_basis[i] : nullptr;
    const std::string why = view_mismatch(index, doc.views[i], basis);
    if (why.empty()) {
      f.views.push_back(doc.views[i]);
    } else if (left_out) {
      left_out->push_back(why);
    }
  }
  new_index[doc.views.size()] = static_cast<int>(f.views.size());
  for (MshRawSection& r : f.raw_sections)
    if (r.view >= 0) r.view = new_index[std::min<std::size_t>(static_cast<std::size_t>(r.view), doc.views.size())];
  return f;
}

std::vector<std::string> views_left_out(const MshDocument& doc) {
  std::vector<std::string> why;
  if (!doc.views.empty()) to_msh(doc, &why);
  return why;
}

MshDocument read_document(const std::string& path) { return to_document(read_msh(path), path); }

std::string format_document(const MshDocument& doc, int version_major, bool with_pass_through) {
  MshWriteOptions opt;
  opt.version_major = version_major;
  return format_msh(to_msh(doc, nullptr, with_pass_through), opt);
}

void stream_document(const MshDocument& doc, const std::function<void(std::string_view)>& sink, int version_major,
                     bool with_pass_through) {
  MshWriteOptions opt;
  opt.version_major = version_major;
  stream_msh(to_msh(doc, nullptr, with_pass_through), sink, opt);
}

void write_document(const std::string& path, const MshDocument& doc, int version_major) {
  MshWriteOptions opt;
  opt.version_major = version_major;
  write_msh(path, to_msh(doc), opt);
}

}  // namespace quadlasso
