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
  for (const MshEntity& e : f.entities)
    if (e.dim < 0 || e.dim > 3) refuse(version, fmt::format("entity {} has dimension {}", e.tag, e.dim));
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
  if (f.element_data.empty()) return;
  std::unordered_set<std::size_t> elements;
  for (const MshElementBlock& b : f.element_blocks) elements.insert(b.tags.begin(), b.tags.end());
  for (const MshElementData& d : f.element_data) {
    if (d.name.find_first_of("\"\n\r") != std::string::npos)
      refuse(version, fmt::format("view name \"{}\" contains a double quote or a line break", d.name));
    if (d.values.size() != d.tags.size())
      refuse(version, fmt::format("view \"{}\" has {} element tags but {} values", d.name, d.tags.size(), d.values.size()));
    if (!std::isfinite(d.time)) refuse(version, fmt::format("view \"{}\" has a time that is not a finite number", d.name));
    std::unordered_set<std::size_t> seen;
    for (std::size_t i = 0; i < d.tags.size(); ++i) {
      if (!elements.count(d.tags[i]))
        refuse(version, fmt::format("view \"{}\" has a value for element {}, which the mesh does not have", d.name, d.tags[i]));
      if (!seen.insert(d.tags[i]).second)
        refuse(version, fmt::format("view \"{}\" has two values for element {}", d.name, d.tags[i]));
      // Gmsh would read "nan" or "inf" as a number of its own choosing, or stop reading.
      if (!std::isfinite(d.values[i]))
        refuse(version, fmt::format("view \"{}\" has a value for element {} that is not a finite number", d.name, d.tags[i]));
    }
  }
}

// Where an element's lines are: the first number it is written with and how many lines (more
// than one only in msh 2.2, for an element in several physical groups).
using LineSpan = std::pair<std::size_t, std::size_t>;

// The $ElementData sections, one per view, in the layout Gmsh writes: one string tag (the name),
// one real tag (the time), three integer tags (time step, one component, number of values).
void write_element_data(Emitter& out, const MshFile& f, const std::function<LineSpan(std::size_t)>& span) {
  for (const MshElementData& d : f.element_data) {
    std::size_t n = 0;
    for (std::size_t t : d.tags) n += span(t).second;
    out.text("$ElementData\n1\n\"");
    out.text(d.name);
    out.text("\"\n1\n");
    out.real(d.time);
    out.text("\n3\n");
    out.integer(d.time_step);
    out.text("\n1\n");
    out.uinteger(n);
    out.nl();
    for (std::size_t i = 0; i < d.tags.size(); ++i) {
      const LineSpan s = span(d.tags[i]);
      for (std::size_t k = 0; k < s.second; ++k) {
        out.uinteger(s.first + k);
        out.sp();
        out.real(d.values[i]);
        out.nl();
      }
    }
    out.text("$EndElementData\n");
  }
}

void write_header(Emitter& out, const MshFile& f, std::string_view version) {
  out.text("$MeshFormat\n");
  out.text(version);
  out.text(" 0 8\n$EndMeshFormat\n");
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

void write41(Emitter& out, const MshFile& f) {
  write_header(out, f, "4.1");
  write_entities41(out, f);
  // Like Gmsh, a file without mesh has no $Nodes and $Elements: Gmsh warns about the tag range of
  // an empty $Nodes header.
  if (!f.node_blocks.empty()) write_nodes41(out, f);
  if (!f.element_blocks.empty()) write_elements41(out, f);
  write_element_data(out, f, [](std::size_t tag) { return LineSpan{tag, 1}; });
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

void write22(Emitter& out, const MshFile& f) {
  write_header(out, f, "2.2");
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
  std::unordered_map<std::size_t, LineSpan> spans;
  const bool keep_spans = repeats && !f.element_data.empty();
  out.text("$Elements\n");
  out.uinteger(lines);
  out.nl();
  for (std::size_t bi = 0; bi < f.element_blocks.size(); ++bi) {
    const MshElementBlock& b = f.element_blocks[bi];
    const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b.type));
    for (std::size_t i = 0; i < b.tags.size(); ++i) {
      if (keep_spans) spans[b.tags[i]] = {number + 1, phys[bi]->size()};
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
  write_element_data(out, f, [&](std::size_t tag) { return keep_spans ? spans.at(tag) : LineSpan{tag, 1}; });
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

std::string format_msh(const MshFile& file, const MshWriteOptions& opt) {
  const int version = checked_version(opt);
  validate(file, version);
  std::string text;
  // Growing an 80 MB string by doubling costs more than formatting it: reserve a generous
  // estimate instead (pages never written are never touched).
  std::size_t estimate = 4096;
  for (const MshNodeBlock& b : file.node_blocks) estimate += b.tags.size() * 96 + b.uvw.size() * 25;
  for (const MshElementBlock& b : file.element_blocks)
    estimate += (b.tags.size() + b.nodes.size()) * 21 * (version == 2 ? 2 : 1);
  for (const MshElementData& d : file.element_data) estimate += d.tags.size() * 48;
  text.reserve(estimate);
  advise_huge_pages(text.data(), text.capacity());
  Emitter out([&text](std::string_view s) { text.append(s); });
  emit(out, file, version);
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
