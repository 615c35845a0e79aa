#include "quadlasso/io/msh_writer.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <fmt/compile.h>
#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/io/atomic_file.h"

namespace quadlasso {

namespace {

constexpr std::size_t kChunk = std::size_t{1} << 20;

//! Asks for transparent huge pages on a large buffer about to be filled: faulting in a hundred
//! megabytes 4 KiB at a time costs more than formatting them (notably on virtual machines).
//! Only a hint; ignored where unsupported.
void advise_huge_pages(char* data, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (at + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (at + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

//! Formats into a buffer and hands it to a sink about every MiB, so writing a large mesh never
//! holds a second copy of the whole file.
class Emitter {
 public:
  explicit Emitter(std::function<void(std::string_view)> sink) : sink_(std::move(sink)) {}

  void text(std::string_view s) {
    buf_.append(s.data(), s.data() + s.size());
    maybe_flush();
  }
  void integer(long long v) {
    const fmt::format_int f(v);
    buf_.append(f.data(), f.data() + f.size());
  }
  void uinteger(unsigned long long v) {
    const fmt::format_int f(v);
    buf_.append(f.data(), f.data() + f.size());
  }
  //! The shortest text that reads back to the same double (fmt's default for `{}`).
  void real(double v) { fmt::format_to(std::back_inserter(buf_), FMT_COMPILE("{}"), v); }
  void sp() { buf_.push_back(' '); }
  void nl() {
    buf_.push_back('\n');
    maybe_flush();
  }
  void flush() {
    if (buf_.size()) sink_(std::string_view(buf_.data(), buf_.size()));
    buf_.clear();
  }

 private:
  void maybe_flush() {
    if (buf_.size() >= kChunk) flush();
  }
  std::function<void(std::string_view)> sink_;
  fmt::memory_buffer buf_;
};

[[noreturn]] void refuse(int version, const std::string& why) {
  throw OutputError(fmt::format("cannot write the mesh as msh {}: {}", version == 2 ? "2.2" : "4.1", why));
}

// The data comes from code, not from a file, but a malformed MshFile must never produce a file
// Gmsh misreads: it is checked before anything is written.
void validate(const MshFile& f, int version) {
  for (const MshPhysicalName& p : f.physical_names)
    if (p.name.find_first_of("\"\n\r") != std::string::npos)
      refuse(version, fmt::format("physical name \"{}\" contains a double quote or a line break", p.name));
  for (const MshEntity& e : f.entities) {
    if (e.dim < 0 || e.dim > 3) refuse(version, fmt::format("entity {} has dimension {}", e.tag, e.dim));
    // Gmsh (and quadlasso's reader) cannot read "inf" or "nan" back.
    for (double x : e.box)
      if (!std::isfinite(x))
        refuse(version, fmt::format("entity {} of dimension {} has a bounding box that is not finite", e.tag, e.dim));
  }
  for (std::size_t i = 0; i < f.node_blocks.size(); ++i) {
    const MshNodeBlock& b = f.node_blocks[i];
    if (version == 4 && (b.dim < 0 || b.dim > 3))
      refuse(version, fmt::format("node block {} is not classified on an entity (dimension {}, as read from msh 2.2); "
                                  "classify the nodes on entities first",
                                  i + 1, b.dim));
    if (b.xyz.size() != 3 * b.tags.size())
      refuse(version, fmt::format("node block {} has {} nodes but {} coordinates", i + 1, b.tags.size(), b.xyz.size()));
    const std::size_t npar = b.parametric && b.dim > 0 ? static_cast<std::size_t>(b.dim) : 0;
    if (version == 4 && b.uvw.size() != npar * b.tags.size())
      refuse(version, fmt::format("node block {} has {} nodes but {} parametric coordinates", i + 1, b.tags.size(),
                                  b.uvw.size()));
    for (std::size_t t : b.tags)
      if (t == 0) refuse(version, fmt::format("node block {} has a node tag 0", i + 1));
    for (std::size_t k = 0; k < b.xyz.size(); ++k)
      if (!std::isfinite(b.xyz[k]))
        refuse(version, fmt::format("node {} has a coordinate that is not finite", b.tags[k / 3]));
    for (double u : b.uvw)
      if (!std::isfinite(u)) refuse(version, fmt::format("node block {} has a parametric coordinate that is not finite", i + 1));
  }
  for (std::size_t i = 0; i < f.element_blocks.size(); ++i) {
    const MshElementBlock& b = f.element_blocks[i];
    const int per = msh_nodes_per_element(b.type);
    if (per == 0) refuse(version, fmt::format("element block {} has the unknown element type {}", i + 1, b.type));
    if (b.nodes.size() != static_cast<std::size_t>(per) * b.tags.size())
      refuse(version, fmt::format("element block {} has {} elements of {} nodes but {} node tags", i + 1, b.tags.size(),
                                  per, b.nodes.size()));
    if (version == 4 && b.dim != msh_element_dim(b.type))
      refuse(version,
             fmt::format("element block {} holds {}s but has dimension {}", i + 1, msh_element_name(b.type), b.dim));
    for (std::size_t t : b.tags)
      if (t == 0) refuse(version, fmt::format("element block {} has an element tag 0", i + 1));
  }
  if (!f.periodic.empty()) {
    std::unordered_set<std::size_t> node_tags;
    for (const MshNodeBlock& b : f.node_blocks) node_tags.insert(b.tags.begin(), b.tags.end());
    for (const MshPeriodic& p : f.periodic) {
      if (p.dim < 0 || p.dim > 3) refuse(version, fmt::format("periodic entity {} has dimension {}", p.tag, p.dim));
      if (!p.affine.empty() && p.affine.size() != 16)
        refuse(version, fmt::format("periodic entity {} has {} affine values (0 or 16)", p.tag, p.affine.size()));
      for (double x : p.affine)
        if (!std::isfinite(x)) refuse(version, fmt::format("periodic entity {} has an affine value that is not finite", p.tag));
      if (p.nodes.size() % 2) refuse(version, fmt::format("periodic entity {} has an odd number of node tags", p.tag));
      for (std::size_t v : p.nodes)
        if (!node_tags.count(v))
          refuse(version, fmt::format("the periodic correspondence of entity {} (dimension {}) names node {}, which the "
                                      "mesh does not have",
                                      p.tag, p.dim, v));
    }
  }
  for (const MshRawSection& r : f.raw_sections) {
    const bool name_ok = r.name.size() > 1 && r.name[0] == '$' && r.name.compare(0, 4, "$End") != 0 &&
                         r.name.find_first_of(" \t\r\n\v\f") == std::string::npos;
    if (!name_ok) refuse(version, fmt::format("section name \"{}\" is not a $Name without spaces", r.name));
    const std::string end = "$End" + r.name.substr(1);
    auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; };
    if (!r.body.empty() && (!space(r.body.front()) || !space(r.body.back())))
      refuse(version, fmt::format("the text of section {} does not start and end with a space or line break", r.name));
    for (std::size_t at = r.body.find(end); at != std::string::npos; at = r.body.find(end, at + 1)) {
      const std::size_t after = at + end.size();
      if ((at == 0 || space(r.body[at - 1])) && (after == r.body.size() || space(r.body[after])))
        refuse(version, fmt::format("the text of section {} contains its own end marker {}", r.name, end));
    }
  }
  if (f.views.empty()) return;
  std::unordered_map<std::size_t, int> element_nodes;  // element tag -> nodes per element
  for (const MshElementBlock& b : f.element_blocks)
    for (std::size_t t : b.tags) element_nodes.emplace(t, msh_nodes_per_element(b.type));
  std::unordered_set<std::size_t> nodes;
  for (const MshNodeBlock& b : f.node_blocks) nodes.insert(b.tags.begin(), b.tags.end());
  for (const MshView& d : f.views) {
    const std::string name = fmt::format("view \"{}\"", d.name());
    for (const std::string& t : d.string_tags)
      if (t.find_first_of("\"\n\r") != std::string::npos)
        refuse(version, fmt::format("view string tag \"{}\" contains a double quote or a line break", t));
    for (double t : d.real_tags)
      if (!std::isfinite(t)) refuse(version, fmt::format("{} has a real tag that is not a finite number", name));
    if (d.int_tags.size() < 3)
      refuse(version, fmt::format("{} has {} integer tags, not the 3 a view needs", name, d.int_tags.size()));
    if (d.components < 1 || d.int_tags[1] != d.components)
      refuse(version, fmt::format("{} has {} components but its second integer tag says {}", name, d.components, d.int_tags[1]));
    const bool per_node = d.kind == MshView::Kind::element_node_data;
    const bool node_view = d.kind == MshView::Kind::node_data;
    if (per_node && d.nodes_per_element.size() != d.tags.size())
      refuse(version, fmt::format("{} has {} elements but {} node counts", name, d.tags.size(), d.nodes_per_element.size()));
    std::size_t values = 0;
    for (std::size_t i = 0; i < d.tags.size(); ++i)
      values += static_cast<std::size_t>(d.components) * (per_node ? static_cast<std::size_t>(std::max(d.nodes_per_element[i], 0)) : 1);
    if (d.values.size() != values)
      refuse(version, fmt::format("{} has {} entries needing {} values but has {}", name, d.tags.size(), values, d.values.size()));
    std::unordered_set<std::size_t> seen;
    for (std::size_t i = 0; i < d.tags.size(); ++i) {
      const char* what = node_view ? "node" : "element";
      if (node_view ? !nodes.count(d.tags[i]) : !element_nodes.count(d.tags[i]))
        refuse(version, fmt::format("{} has a value for {} {}, which the mesh does not have", name, what, d.tags[i]));
      if (!seen.insert(d.tags[i]).second) refuse(version, fmt::format("{} has two values for {} {}", name, what, d.tags[i]));
      if (per_node && d.nodes_per_element[i] != element_nodes.at(d.tags[i]))
        refuse(version, fmt::format("{} gives element {} values at {} nodes, but it has {}", name, d.tags[i],
                                    d.nodes_per_element[i], element_nodes.at(d.tags[i])));
    }
    // Gmsh would read "nan" or "inf" as a number of its own choosing, or stop reading.
    for (double x : d.values)
      if (!std::isfinite(x)) refuse(version, fmt::format("{} has a value that is not a finite number", name));
  }
}

// Where an element's lines are: the first number it is written with and how many lines (more
// than one only in msh 2.2, for an element in several physical groups).
using LineSpan = std::pair<std::size_t, std::size_t>;

// One view section, in the layout Gmsh writes (the same in both formats).
void write_view(Emitter& out, const MshView& d, const std::function<LineSpan(std::size_t)>& span) {
  const bool per_node = d.kind == MshView::Kind::element_node_data;
  std::size_t lines = 0;
  for (std::size_t t : d.tags) lines += span(t).second;
  out.text(d.section());
  out.nl();
  out.uinteger(d.string_tags.size());
  out.nl();
  for (const std::string& t : d.string_tags) {
    out.text("\"");
    out.text(t);
    out.text("\"\n");
  }
  out.uinteger(d.real_tags.size());
  out.nl();
  for (double t : d.real_tags) {
    out.real(t);
    out.nl();
  }
  out.uinteger(d.int_tags.size());
  out.nl();
  for (std::size_t i = 0; i < d.int_tags.size(); ++i) {
    if (i == 2) out.uinteger(lines);
    else out.integer(d.int_tags[i]);
    out.nl();
  }
  std::size_t at = 0;
  for (std::size_t i = 0; i < d.tags.size(); ++i) {
    const std::size_t count =
        static_cast<std::size_t>(d.components) * (per_node ? static_cast<std::size_t>(d.nodes_per_element[i]) : 1);
    const LineSpan s = span(d.tags[i]);
    for (std::size_t k = 0; k < s.second; ++k) {
      out.uinteger(s.first + k);
      if (per_node) {
        out.sp();
        out.integer(d.nodes_per_element[i]);
      }
      for (std::size_t c = 0; c < count; ++c) {
        out.sp();
        out.real(d.values[at + c]);
      }
      out.nl();
    }
    at += count;
  }
  out.text("$End");
  out.text(d.section() + 1);
  out.nl();
}

// $Periodic. msh 2.2 has no periodic points: Gmsh writes only the other entities there.
void write_periodic(Emitter& out, const MshFile& f, int version) {
  std::vector<const MshPeriodic*> list;
  for (const MshPeriodic& p : f.periodic)
    if (version == 4 || p.dim > 0) list.push_back(&p);
  if (list.empty()) return;
  out.text("$Periodic\n");
  out.uinteger(list.size());
  out.nl();
  for (const MshPeriodic* p : list) {
    out.integer(p->dim);
    out.sp();
    out.integer(p->tag);
    out.sp();
    out.integer(p->master);
    out.nl();
    if (version == 4) {
      out.uinteger(p->affine.size());
      for (double x : p->affine) {
        out.sp();
        out.real(x);
      }
      out.nl();
    } else if (!p->affine.empty()) {
      out.text("Affine");
      for (double x : p->affine) {
        out.sp();
        out.real(x);
      }
      out.nl();
    }
    out.uinteger(p->nodes.size() / 2);
    out.nl();
    for (std::size_t i = 0; i + 1 < p->nodes.size(); i += 2) {
      out.uinteger(p->nodes[i]);
      out.sp();
      out.uinteger(p->nodes[i + 1]);
      out.nl();
    }
  }
  out.text("$EndPeriodic\n");
}

void write_raw(Emitter& out, const MshRawSection& r) {
  out.text(r.name);
  out.text(r.body);
  out.text("$End");
  out.text(std::string_view(r.name).substr(1));
  out.nl();
}

// Sections as they follow each other: the mesh's, each followed by the raw sections that came
// after it; raw sections that followed a section no longer written come after the mesh. Then the
// views, each with its appended $MeshFormat (and mesh) and the raw sections before it.
struct Layout {
  const MshFile& f;
  std::string_view version;
  std::function<void(Emitter&)> mesh;                    // the mesh sections after $MeshFormat
  std::function<LineSpan(std::size_t)> element_span;     // element tag -> lines (msh 2.2 repeats)
};

void write_format(Emitter& out, std::string_view version) {
  out.text("$MeshFormat\n");
  out.text(version);
  out.text(" 0 8\n$EndMeshFormat\n");
}

void write_views(Emitter& out, const Layout& l) {
  const MshFile& f = l.f;
  const auto node_span = [](std::size_t tag) { return LineSpan{tag, 1}; };
  for (std::size_t i = 0; i < f.views.size(); ++i) {
    const MshView& v = f.views[i];
    if (v.appended) {
      write_format(out, l.version);
      if (v.appended_mesh) l.mesh(out);
    }
    for (const MshRawSection& r : f.raw_sections)
      if (r.view == static_cast<int>(i)) write_raw(out, r);
    write_view(out, v, v.kind == MshView::Kind::node_data ? std::function<LineSpan(std::size_t)>(node_span) : l.element_span);
  }
  for (const MshRawSection& r : f.raw_sections)
    if (r.view >= static_cast<int>(f.views.size())) write_raw(out, r);
}

//! Calls `section(name)` for each mesh section in order, writing after each the raw sections
//! that followed it, and after the last the raw sections whose section is not written.
class MeshSections {
 public:
  MeshSections(Emitter& out, const MshFile& f) : out_(out), f_(f) {}
  void done(std::string_view name) {
    written_.emplace_back(name);
    for (const MshRawSection& r : f_.raw_sections)
      if (r.view < 0 && r.after == name) write_raw(out_, r);
  }
  void finish() {
    for (const MshRawSection& r : f_.raw_sections)
      if (r.view < 0 && std::find(written_.begin(), written_.end(), r.after) == written_.end()) write_raw(out_, r);
  }

 private:
  Emitter& out_;
  const MshFile& f_;
  std::vector<std::string> written_;
};

void write_physical_names(Emitter& out, const MshFile& f) {
  if (!f.physical_names.empty()) {
    out.text("$PhysicalNames\n");
    out.uinteger(f.physical_names.size());
    out.nl();
    for (const MshPhysicalName& p : f.physical_names) {
      out.integer(p.dim);
      out.sp();
      out.integer(p.tag);
      out.text(" \"");
      out.text(p.name);
      out.text("\"\n");
    }
    out.text("$EndPhysicalNames\n");
  }
}

void write_entities41(Emitter& out, const MshFile& f) {
  if (f.entities.empty()) return;
  std::size_t count[4] = {0, 0, 0, 0};
  for (const MshEntity& e : f.entities) ++count[e.dim];
  out.text("$Entities\n");
  for (int d = 0; d < 4; ++d) {
    if (d) out.sp();
    out.uinteger(count[d]);
  }
  out.nl();
  // The header counts points first, then curves, surfaces, volumes: write them in that order
  // whatever the order of the vector.
  for (int d = 0; d < 4; ++d) {
    for (const MshEntity& e : f.entities) {
      if (e.dim != d) continue;
      out.integer(e.tag);
      for (int k = 0; k < (d == 0 ? 3 : 6); ++k) {
        out.sp();
        out.real(e.box[static_cast<std::size_t>(k)]);
      }
      out.sp();
      out.uinteger(e.physicals.size());
      for (int p : e.physicals) {
        out.sp();
        out.integer(p);
      }
      if (d > 0) {
        out.sp();
        out.uinteger(e.bounding.size());
        for (int b : e.bounding) {
          out.sp();
          out.integer(b);
        }
      }
      out.nl();
    }
  }
  out.text("$EndEntities\n");
}

template <class Blocks>
void tag_range(const Blocks& blocks, std::size_t& count, std::size_t& lo, std::size_t& hi) {
  count = 0;
  lo = std::numeric_limits<std::size_t>::max();
  hi = 0;
  for (const auto& b : blocks) {
    count += b.tags.size();
    for (std::size_t t : b.tags) {
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
  }
  if (count == 0) lo = 0;
}

void write_nodes41(Emitter& out, const MshFile& f) {
  std::size_t count = 0, lo = 0, hi = 0;
  tag_range(f.node_blocks, count, lo, hi);
  out.text("$Nodes\n");
  out.uinteger(f.node_blocks.size());
  out.sp();
  out.uinteger(count);
  out.sp();
  out.uinteger(lo);
  out.sp();
  out.uinteger(hi);
  out.nl();
  for (const MshNodeBlock& b : f.node_blocks) {
    out.integer(b.dim);
    out.sp();
    out.integer(b.tag);
    out.text(b.parametric ? " 1 " : " 0 ");
    out.uinteger(b.tags.size());
    out.nl();
    for (std::size_t t : b.tags) {
      out.uinteger(t);
      out.nl();
    }
    const std::size_t npar = b.parametric && b.dim > 0 ? static_cast<std::size_t>(b.dim) : 0;
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      out.real(b.xyz[3 * i]);
      out.sp();
      out.real(b.xyz[3 * i + 1]);
      out.sp();
      out.real(b.xyz[3 * i + 2]);
      for (std::size_t k = 0; k < npar; ++k) {
        out.sp();
        out.real(b.uvw[npar * i + k]);
      }
      out.nl();
    }
  }
  out.text("$EndNodes\n");
}

void write_elements41(Emitter& out, const MshFile& f) {
  std::size_t count = 0, lo = 0, hi = 0;
  tag_range(f.element_blocks, count, lo, hi);
  out.text("$Elements\n");
  out.uinteger(f.element_blocks.size());
  out.sp();
  out.uinteger(count);
  out.sp();
  out.uinteger(lo);
  out.sp();
  out.uinteger(hi);
  out.nl();
  for (const MshElementBlock& b : f.element_blocks) {
    const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b.type));
    out.integer(b.dim);
    out.sp();
    out.integer(b.tag);
    out.sp();
    out.integer(b.type);
    out.sp();
    out.uinteger(b.tags.size());
    out.nl();
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      out.uinteger(b.tags[i]);
      for (std::size_t k = 0; k < per; ++k) {
        out.sp();
        out.uinteger(b.nodes[per * i + k]);
      }
      out.nl();
    }
  }
  out.text("$EndElements\n");
}

// The mesh sections of msh 4.1 after $MeshFormat; `sections` (when given) places raw sections.
void write_mesh41(Emitter& out, const MshFile& f, MeshSections* sections) {
  auto done = [&](std::string_view name) {
    if (sections) sections->done(name);
  };
  write_physical_names(out, f);
  done("$PhysicalNames");
  write_entities41(out, f);
  done("$Entities");
  // Like Gmsh, a file without mesh has no $Nodes and $Elements: Gmsh warns about the tag range of
  // an empty $Nodes header.
  if (!f.node_blocks.empty()) write_nodes41(out, f);
  done("$Nodes");
  if (!f.element_blocks.empty()) write_elements41(out, f);
  done("$Elements");
  write_periodic(out, f, 4);
  done("$Periodic");
}

void write41(Emitter& out, const MshFile& f) {
  write_format(out, "4.1");
  MeshSections sections(out, f);
  sections.done("$MeshFormat");
  write_mesh41(out, f, &sections);
  sections.finish();
  const auto own = [](std::size_t tag) { return LineSpan{tag, 1}; };
  write_views(out, Layout{f, "4.1", [&f](Emitter& o) { write_mesh41(o, f, nullptr); }, own});
}

// The physical tags the elements of each entity are written with in msh 2.2: one line per
// distinct physical group, or one line with physical 0 when it has none.
std::map<std::pair<int, int>, std::vector<int>> physicals22(const MshFile& f) {
  std::map<std::pair<int, int>, std::vector<int>> of;
  for (const MshEntity& e : f.entities) {
    const auto [it, fresh] = of.try_emplace({e.dim, e.tag});
    if (!fresh) continue;  // an entity listed twice: the first one counts, as in find_entity
    std::vector<int>& out = it->second;
    std::set<int> seen;
    for (int p : e.physicals)
      if (p != 0 && seen.insert(p).second) out.push_back(p);
  }
  return of;
}

// The mesh sections of msh 2.2 after $MeshFormat; `sections` (when given) places raw sections.
// With `spans`, where each element's lines went (needed by element views when lines repeat).
void write_mesh22(Emitter& out, const MshFile& f, MeshSections* sections,
                  std::unordered_map<std::size_t, LineSpan>* spans, bool* renumbered) {
  auto done = [&](std::string_view name) {
    if (sections) sections->done(name);
  };
  write_physical_names(out, f);
  done("$PhysicalNames");
  out.text("$Nodes\n");
  out.uinteger(f.node_count());
  out.nl();
  for (const MshNodeBlock& b : f.node_blocks) {
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      out.uinteger(b.tags[i]);
      out.sp();
      out.real(b.xyz[3 * i]);
      out.sp();
      out.real(b.xyz[3 * i + 1]);
      out.sp();
      out.real(b.xyz[3 * i + 2]);
      out.nl();
    }
  }
  out.text("$EndNodes\n");
  done("$Nodes");

  const std::map<std::pair<int, int>, std::vector<int>> physicals_of = physicals22(f);
  static const std::vector<int> kNoPhysical = {0};
  std::vector<const std::vector<int>*> phys;
  phys.reserve(f.element_blocks.size());
  std::size_t lines = 0;
  bool repeats = false;
  for (const MshElementBlock& b : f.element_blocks) {
    const auto it = physicals_of.find({b.dim, b.tag});
    phys.push_back(it == physicals_of.end() || it->second.empty() ? &kNoPhysical : &it->second);
    lines += phys.back()->size() * b.tags.size();
    if (phys.back()->size() > 1 && !b.tags.empty()) repeats = true;
  }
  // Gmsh numbers the lines of msh 2.2 1, 2, 3, ... in the order written, so an element in two
  // groups becomes two consecutive numbers. When no element is repeated the elements keep their
  // own tags (for a file Gmsh wrote those are the same numbers); when some are, every line is
  // numbered as Gmsh does, since the repeats need tags of their own.
  std::size_t number = 0;
  // With repeats the views must name the renumbered lines: where each element went is kept.
  const bool keep_spans = repeats && spans != nullptr;
  if (renumbered) *renumbered = repeats;
  out.text("$Elements\n");
  out.uinteger(lines);
  out.nl();
  for (std::size_t bi = 0; bi < f.element_blocks.size(); ++bi) {
    const MshElementBlock& b = f.element_blocks[bi];
    const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b.type));
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      if (keep_spans) (*spans)[b.tags[i]] = {number + 1, phys[bi]->size()};
      for (int p : *phys[bi]) {
        out.uinteger(repeats ? ++number : b.tags[i]);
        out.sp();
        out.integer(b.type);
        out.text(" 2 ");
        out.integer(p);
        out.sp();
        out.integer(b.tag);
        for (std::size_t k = 0; k < per; ++k) {
          out.sp();
          out.uinteger(b.nodes[per * i + k]);
        }
        out.nl();
      }
    }
  }
  out.text("$EndElements\n");
  done("$Elements");
  write_periodic(out, f, 2);
  done("$Periodic");
}

void write22(Emitter& out, const MshFile& f) {
  write_format(out, "2.2");
  MeshSections sections(out, f);
  sections.done("$MeshFormat");
  bool element_views = false;
  for (const MshView& v : f.views) element_views |= v.kind != MshView::Kind::node_data;
  std::unordered_map<std::size_t, LineSpan> spans;
  bool renumbered = false;
  write_mesh22(out, f, &sections, element_views ? &spans : nullptr, &renumbered);
  sections.finish();
  const auto span = [&](std::size_t tag) { return renumbered ? spans.at(tag) : LineSpan{tag, 1}; };
  write_views(out, Layout{f, "2.2", [&f](Emitter& o) { write_mesh22(o, f, nullptr, nullptr, nullptr); }, span});
}

int checked_version(const MshWriteOptions& opt) {
  if (opt.version_major != 4 && opt.version_major != 2)
    throw OutputError(
        fmt::format("cannot write msh version {}: only 4 (4.1) and 2 (2.2) are supported", opt.version_major));
  return opt.version_major;
}

void emit(Emitter& out, const MshFile& file, int version) {
  if (version == 4)
    write41(out, file);
  else
    write22(out, file);
  out.flush();
}

}  // namespace

void stream_msh(const MshFile& file, const std::function<void(std::string_view)>& sink, const MshWriteOptions& opt) {
  const int version = checked_version(opt);
  validate(file, version);
  Emitter out(sink);
  emit(out, file, version);
}

std::string format_msh(const MshFile& file, const MshWriteOptions& opt) {
  const int version = checked_version(opt);
  std::string text;
  // Growing an 80 MB string by doubling costs more than formatting it: reserve a generous
  // estimate instead (pages never written are never touched).
  std::size_t estimate = 4096;
  for (const MshNodeBlock& b : file.node_blocks) estimate += b.tags.size() * 96 + b.uvw.size() * 25;
  for (const MshElementBlock& b : file.element_blocks)
    estimate += (b.tags.size() + b.nodes.size()) * 21 * (version == 2 ? 2 : 1);
  for (const MshView& d : file.views) estimate += d.tags.size() * 16 + d.values.size() * 25;
  for (const MshRawSection& r : file.raw_sections) estimate += r.body.size() + 64;
  text.reserve(estimate);
  advise_huge_pages(text.data(), text.capacity());
  stream_msh(file, [&text](std::string_view s) { text.append(s); }, opt);
  return text;
}

void write_msh(const std::string& path, const MshFile& file, const MshWriteOptions& opt) {
  const int version = checked_version(opt);
  validate(file, version);
  AtomicFile f(path);
  Emitter out([&f](std::string_view s) { f.write(s); });
  emit(out, file, version);
  f.commit();
}

}  // namespace quadlasso
