#include "quadlasso/io/msh_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"

namespace quadlasso {

namespace {

// The reader is a hand-written tokenizer: a .msh file is a stream of whitespace-separated
// tokens (as Gmsh's own fscanf-based reader sees it), except for the quoted physical names.
// Everything read from the file is untrusted: counts are checked against the bytes left before
// anything is reserved, every token is checked to be wholly a number, and every error names the
// file and line.

constexpr std::array<bool, 256> make_space_table() {
  std::array<bool, 256> t{};
  t[static_cast<unsigned char>(' ')] = true;
  t[static_cast<unsigned char>('\t')] = true;
  t[static_cast<unsigned char>('\n')] = true;
  t[static_cast<unsigned char>('\r')] = true;
  t[static_cast<unsigned char>('\v')] = true;
  t[static_cast<unsigned char>('\f')] = true;
  return t;
}
constexpr std::array<bool, 256> kSpace = make_space_table();

inline bool is_space(char c) { return kSpace[static_cast<unsigned char>(c)]; }

// A token as it may appear in a one-line message: quoted, control and non-ASCII bytes escaped,
// long tokens cut.
std::string show(std::string_view tok) {
  constexpr std::size_t kMax = 40;
  std::string s = "'";
  for (std::size_t i = 0; i < tok.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(tok[i]);
    if (c >= 0x20 && c < 0x7f)
      s += static_cast<char>(c);
    else
      s += fmt::format("\\x{:02x}", c);
  }
  if (tok.size() > kMax) s += "...";
  s += "'";
  return s;
}

bool parse_u64(std::string_view t, std::uint64_t& v) {
  std::size_t i = 0;
  if (!t.empty() && t[0] == '+') i = 1;
  if (i == t.size()) return false;
  std::uint64_t r = 0;
  for (; i < t.size(); ++i) {
    const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(t[i])) - '0';
    if (d > 9) return false;
    if (r > (std::numeric_limits<std::uint64_t>::max() - d) / 10) return false;
    r = r * 10 + d;
  }
  v = r;
  return true;
}

bool parse_i64(std::string_view t, std::int64_t& v) {
  const bool neg = !t.empty() && t[0] == '-';
  std::uint64_t u = 0;
  if (neg) {
    if (t.size() < 2 || t[1] == '+' || !parse_u64(t.substr(1), u)) return false;
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()) + 1) return false;
    v = u == 0 ? 0 : -static_cast<std::int64_t>(u - 1) - 1;
    return true;
  }
  if (!parse_u64(t, u) || u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return false;
  v = static_cast<std::int64_t>(u);
  return true;
}

enum class Range { refuse, clamp };

// For a decimal number out of the range of double: whether it is too large (rather than too
// small). Its magnitude is 10^(position of the first non-zero digit + exponent); decided here
// rather than by strtod, whose decimal point depends on the locale.
bool overflows(std::string_view t) {
  std::size_t i = (!t.empty() && t[0] == '-') ? 1 : 0;
  long long pos = 0;  // digits before the decimal point, from the first non-zero one
  bool nonzero = false, point = false;
  long long leading_zeros = 0;
  for (; i < t.size() && t[i] != 'e' && t[i] != 'E'; ++i) {
    if (t[i] == '.') {
      point = true;
    } else if (!nonzero && t[i] == '0') {
      if (point) ++leading_zeros;
    } else {
      nonzero = true;
      if (!point) ++pos;
    }
  }
  if (!nonzero) return false;
  if (pos == 0) pos = -leading_zeros;
  long long exp = 0;
  bool neg = false;
  if (i < t.size()) {
    ++i;
    if (i < t.size() && (t[i] == '-' || t[i] == '+')) neg = t[i++] == '-';
    for (; i < t.size(); ++i) exp = std::min<long long>(exp * 10 + (t[i] - '0'), 1000000);
  }
  return pos + (neg ? -exp : exp) > 0;
}

// Parses a whole token as a double. Returns false when it is not a number. Values too large for
// a double are refused or clamped to the largest finite double (Gmsh prints the empty bounding
// box of an entity as +-1.797693134862316e+308, which is just above DBL_MAX); values too small
// become zero, as with any C reader.
bool parse_double(std::string_view t, double& v, Range range) {
  if (!t.empty() && t[0] == '+') {
    t.remove_prefix(1);
    if (t.empty() || t[0] == '-' || t[0] == '+') return false;
  }
  if (t.empty()) return false;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v, std::chars_format::general);
  if (end != t.data() + t.size()) return false;
  if (ec == std::errc()) return true;
  if (ec != std::errc::result_out_of_range) return false;
  const bool negative = t[0] == '-';
  if (overflows(t)) {
    if (range == Range::refuse) return false;
    v = negative ? -std::numeric_limits<double>::max() : std::numeric_limits<double>::max();
    return true;
  }
  v = negative ? -0.0 : 0.0;
  return true;
}

//! Reserves room for a large array that is then filled front to back, asking the kernel for
//! transparent huge pages: faulting in tens of megabytes 4 KiB at a time otherwise costs more than
//! parsing them (notably on virtual machines). Only a hint; ignored where unsupported.
template <class T>
void reserve_large(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::size_t bytes = n * sizeof(T);
  if (bytes < 2 * kHuge) return;
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t begin = (at + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (at + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

//! A hash for tags that a file cannot aim at: std::hash of an integer is the integer itself, so
//! tags chosen as multiples of a bucket count would all land in one bucket and make reading
//! quadratic. Mixing with a per-process seed prevents that.
struct SeededHash {
  static std::uint64_t seed() {
    static const std::uint64_t s =
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
        static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(&s));
    return s;
  }
  std::size_t operator()(std::uint64_t x) const {
    // splitmix64 finaliser
    x += seed() + 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return static_cast<std::size_t>(x ^ (x >> 31));
  }
};

//! A set of physical tags kept in insertion order. Usually one to three tags, searched linearly;
//! a hash set takes over when a (hostile) file lists many, so membership stays O(1).
class PhysicalSet {
 public:
  bool insert(int tag) {
    if (!index_.empty()) {
      if (!index_.insert(tag).second) return false;
    } else {
      if (std::find(tags_.begin(), tags_.end(), tag) != tags_.end()) return false;
      if (tags_.size() >= 16) {
        index_.insert(tags_.begin(), tags_.end());
        index_.insert(tag);
      }
    }
    tags_.push_back(tag);
    return true;
  }
  bool contains(int tag) const {
    if (!index_.empty()) return index_.count(tag) != 0;
    return std::find(tags_.begin(), tags_.end(), tag) != tags_.end();
  }
  bool empty() const { return tags_.empty(); }
  void clear() {
    tags_.clear();
    // A fresh set: clearing a large one would cost its bucket count every time.
    if (!index_.empty()) index_ = {};
  }
  std::vector<int> take() { return std::move(tags_); }

 private:
  std::vector<int> tags_;
  std::unordered_set<int, SeededHash> index_;
};

//! Maps positive tags (node or element tags) to a 32-bit value. Tags up to a limit derived from
//! the announced count live in a dense array (the usual case: Gmsh numbers 1..N); larger ones in
//! a hash map, so a sparse or hostile numbering cannot make the array huge.
class TagIndex {
 public:
  explicit TagIndex(std::uint64_t dense_limit) : limit_(dense_limit) {}

  //! Room for tags below `n` (typically the largest tag expected).
  void reserve(std::uint64_t n) { reserve_large(dense_, static_cast<std::size_t>(std::min(n, limit_))); }

  //! False when the tag is already present.
  bool insert(std::uint64_t tag, std::uint32_t value) {
    if (tag < limit_) {
      if (tag >= dense_.size()) {
        std::uint64_t n = std::max<std::uint64_t>(tag + 1, 2 * static_cast<std::uint64_t>(dense_.size()) + 1024);
        dense_.resize(static_cast<std::size_t>(std::min(n, limit_)), 0);
      }
      std::uint32_t& slot = dense_[static_cast<std::size_t>(tag)];
      if (slot) return false;
      slot = value + 1;
      return true;
    }
    return sparse_.emplace(tag, value).second;
  }

  bool find(std::uint64_t tag, std::uint32_t& value) const {
    if (tag < dense_.size()) {
      const std::uint32_t slot = dense_[static_cast<std::size_t>(tag)];
      if (!slot) return false;
      value = slot - 1;
      return true;
    }
    if (tag < limit_ || sparse_.empty()) return false;
    const auto it = sparse_.find(tag);
    if (it == sparse_.end()) return false;
    value = it->second;
    return true;
  }

 private:
  std::uint64_t limit_;
  std::vector<std::uint32_t> dense_;
  std::unordered_map<std::uint64_t, std::uint32_t, SeededHash> sparse_;
};

std::uint64_t dense_limit_for(std::uint64_t count) { return 8 * count + 4096; }

// An entity derived from the elementary tags of a 2.2 file.
struct DerivedEntity {
  PhysicalSet physicals;
  std::array<double, 6> box{std::numeric_limits<double>::infinity(),  std::numeric_limits<double>::infinity(),
                            std::numeric_limits<double>::infinity(),  -std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  MshFile parse();

 private:
  // ---- messages ----
  [[noreturn]] void fail_at(std::size_t line, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", name_, line, what));
  }
  [[noreturn]] void fail(const std::string& what) const { fail_at(tok_line_, what); }
  std::string in_section() const { return section_.empty() ? std::string() : fmt::format(" in {}", section_); }
  [[noreturn]] void fail_expected(const char* what, std::string_view tok) const {
    if (tok.empty())
      fail(fmt::format("expected {}{}, found the end of the file (is it truncated?)", what, in_section()));
    if (tok[0] == '$')
      fail(fmt::format("expected {}{}, found {} (the section holds less than its counts announce)", what, in_section(),
                       show(tok)));
    fail(fmt::format("expected {}{}, found {}", what, in_section(), show(tok)));
  }

  // ---- tokens ----
  std::string_view next() {
    const char* p = text_.data() + pos_;
    const char* const e = text_.data() + text_.size();
    std::size_t line = line_;
    while (p < e && is_space(*p)) {
      if (*p == '\n') ++line;
      ++p;
    }
    const char* const s = p;
    while (p < e && !is_space(*p)) ++p;
    line_ = line;
    // At the end of a file that ends with a line break, report the last line, not the one after.
    tok_line_ = (s == e && line > 1 && !text_.empty() && text_.back() == '\n') ? line - 1 : line;
    pos_ = static_cast<std::size_t>(p - text_.data());
    return {s, static_cast<std::size_t>(p - s)};
  }

  std::uint64_t read_u64(const char* what) {
    const std::string_view t = next();
    std::uint64_t v = 0;
    if (!parse_u64(t, v)) fail_expected(what, t);
    return v;
  }

  int read_int(const char* what) {
    const std::string_view t = next();
    std::int64_t v = 0;
    if (!parse_i64(t, v) || v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail_expected(what, t);
    return static_cast<int>(v);
  }

  double read_double(const char* what, Range range = Range::refuse) {
    const std::string_view t = next();
    double v = 0;
    if (!parse_double(t, v, range)) {
      double clamped = 0;
      if (range == Range::refuse && parse_double(t, clamped, Range::clamp))
        fail(fmt::format("expected {}{}, found {}, which is too large for a double", what, in_section(), show(t)));
      fail_expected(what, t);
    }
    if (!std::isfinite(v))
      fail(fmt::format("expected {}{}, found {}, which is not a finite number", what, in_section(), show(t)));
    return v;
  }

  //! A count of items that each take at least `tokens_per_item` tokens: refused when the rest of
  //! the file could not hold that many, so a corrupt count cannot make us reserve huge memory.
  std::size_t read_count(const char* what, std::size_t tokens_per_item) {
    const std::uint64_t n = read_u64(what);
    const std::size_t left = text_.size() - pos_;
    // A token takes at least one character and one separator.
    const std::uint64_t max_items = left / (2 * tokens_per_item);
    if (n > max_items)
      fail(fmt::format("{}{} is {}, more than the remaining {} bytes of the file can hold", what, in_section(), n, left));
    return static_cast<std::size_t>(n);
  }

  void expect_end() {
    const std::string end = "$End" + section_.substr(1);
    const std::string_view t = next();
    if (t == end) return;
    if (t.empty()) fail(fmt::format("expected {}, found the end of the file (is it truncated?)", end));
    fail(fmt::format("expected {}, found {} (the section holds more than its counts announce?)", end, show(t)));
  }

  void begin(std::string_view header, bool& seen) {
    section_ = std::string(header);
    if (seen) fail(fmt::format("a second {} section (only one is allowed)", section_));
    seen = true;
  }

  // ---- sections ----
  void parse_mesh_format();
  void parse_appended_format();
  void parse_physical_names();
  void parse_entities41();
  void parse_nodes41();
  void parse_elements41();
  void parse_nodes22();
  void parse_elements22();
  void finish22();
  void parse_periodic();
  void parse_view(std::string_view header);
  void check_views();
  void keep_raw_section(std::string_view header);
  std::size_t find_end(std::string_view header, std::size_t start_line);
  void compare_with_first(std::string_view header, std::size_t header_at);
  std::string read_quoted(const char* what);

  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t tok_line_ = 1;
  std::string section_;

  MshFile file_;
  bool seen_names_ = false, seen_entities_ = false, seen_nodes_ = false, seen_elements_ = false, seen_periodic_ = false;
  TagIndex nodes_{0};
  //! Element tags, each to the index of its block in file_.element_blocks.
  TagIndex elements_{0};
  //! 2.2: the tag of an element line merged into the element of the line before it (an element
  //! written once per physical group), to the element's tag.
  std::unordered_map<std::uint64_t, std::uint64_t, SeededHash> copy_of_;

  // The text of each section of the first mesh (header to end marker), to compare a mesh that is
  // repeated after an appended $MeshFormat with it.
  std::map<std::string, std::string_view> first_text_;
  std::string last_section_ = "$MeshFormat";  // the last section of the first mesh read so far
  bool after_mesh_ = false;         // a view or a second $MeshFormat has been read
  bool pending_appended_ = false;   // a second $MeshFormat whose view has not come yet
  bool pending_mesh_ = false;       // ... and the mesh was repeated after it
  std::size_t appended_line_ = 0;   // the line of that $MeshFormat
  std::set<std::string> repeated_;  // mesh sections repeated since it
  std::vector<std::size_t> view_line_;  // the line of each view's header

  // 2.2: entities derived from elementary tags, keyed by (dim, tag) so they come out sorted.
  std::map<std::pair<int, int>, DerivedEntity> derived_;
};

MshFile Parser::parse() {
  // A UTF-8 byte order mark, as some editors add, is not content.
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  const std::string_view first = next();
  if (first.empty()) fail_at(1, "the file is empty");
  if (first != "$MeshFormat")
    fail(fmt::format("expected $MeshFormat at the start of the file, found {} (not a Gmsh .msh file?)", show(first)));
  section_ = "$MeshFormat";
  parse_mesh_format();

  const bool v41 = file_.version_major == 4;
  for (;;) {
    section_.clear();
    const std::string_view h = next();
    if (h.empty()) break;
    const std::size_t header_at = static_cast<std::size_t>(h.data() - text_.data());
    if (h[0] != '$') fail(fmt::format("expected a section header such as $Nodes, found {}", show(h)));
    if (h.size() > 256) fail(fmt::format("section name {} is too long", show(h)));
    if (h.substr(0, 4) == "$End") fail(fmt::format("{} without a matching section start", show(h)));
    const bool mesh_section =
        h == "$PhysicalNames" || h == "$Nodes" || h == "$Elements" || h == "$Periodic" || (v41 && h == "$Entities");
    if (h == "$MeshFormat") {
      section_ = "$MeshFormat";
      parse_appended_format();
    } else if (mesh_section && pending_appended_) {
      // Gmsh appends a view to a file with the whole mesh again before it.
      compare_with_first(h, header_at);
    } else if (h == "$PhysicalNames") {
      begin(h, seen_names_);
      parse_physical_names();
    } else if (h == "$Nodes") {
      begin(h, seen_nodes_);
      v41 ? parse_nodes41() : parse_nodes22();
    } else if (h == "$Elements") {
      begin(h, seen_elements_);
      v41 ? parse_elements41() : parse_elements22();
    } else if (v41 && h == "$Entities") {
      begin(h, seen_entities_);
      parse_entities41();
    } else if (v41 && (h == "$PartitionedEntities" || h == "$GhostElements")) {
      fail(fmt::format("partitioned meshes are not supported (found {}); save the mesh without partitions", show(h)));
    } else if (h == "$Periodic") {
      begin(h, seen_periodic_);
      parse_periodic();
    } else if (!v41 && h == "$ParametricNodes") {
      fail(
          "$ParametricNodes (msh 2.2 saved with Mesh.SaveParametric=1) is not supported; save as msh 4.1 "
          "(gmsh FILE -save -format msh41 -o OUT.msh) to keep parametric coordinates");
    } else if (h == "$NodeData" || h == "$ElementData" || h == "$ElementNodeData") {
      section_ = std::string(h);
      parse_view(h);
    } else {
      keep_raw_section(h);
    }
    if (mesh_section && !after_mesh_) {
      first_text_[std::string(h)] = text_.substr(header_at, pos_ - header_at);
      last_section_ = std::string(h);
    }
  }
  if (pending_appended_)
    fail_at(appended_line_, "the $MeshFormat here starts an appended part with no view after it (is the file truncated?)");
  if (!v41) finish22();
  check_views();
  return std::move(file_);
}

void Parser::parse_mesh_format() {
  const std::string_view vt = next();
  double version = 0;
  if (!parse_double(vt, version, Range::refuse)) fail_expected("a format version", vt);
  if (version == 4.1) {
    file_.version_major = 4;
    file_.version_minor = 1;
  } else if (version == 2.2) {
    file_.version_major = 2;
    file_.version_minor = 2;
  } else {
    fail(
        fmt::format("msh format version {} is not supported, only 4.1 and 2.2 are; convert it with "
                    "gmsh FILE -save -format msh41 -o OUT.msh",
                    show(vt)));
  }
  const int file_type = read_int("a file type (0 for ASCII)");
  if (file_type == 1)
    fail(fmt::format("{} is a binary .msh; re-save it as ASCII (gmsh FILE -save -format msh{}{} -o OUT.msh)", name_,
                     file_.version_major, file_.version_minor));
  if (file_type != 0) fail(fmt::format("unknown file type {} in $MeshFormat (0 is ASCII, 1 binary)", file_type));
  read_int("a data size");
  expect_end();
}

void Parser::parse_periodic() {
  const bool v41 = file_.version_major == 4;
  const std::size_t n = read_count("the number of periodic entities", 5);
  if (n > 0 && !seen_nodes_) fail("$Periodic comes before $Nodes");
  file_.periodic.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    MshPeriodic p;
    p.dim = read_int("the dimension of a periodic entity");
    if (p.dim < 0 || p.dim > 3) fail(fmt::format("periodic entity dimension {} is not 0, 1, 2 or 3", p.dim));
    p.tag = read_int("the tag of a periodic entity");
    p.master = read_int("the tag of its master entity");
    if (v41) {
      const std::size_t na = read_count("the number of affine transform values", 1);
      if (na != 0 && na != 16) fail(fmt::format("a periodic entity has {} affine transform values (0 or 16)", na));
      for (std::size_t k = 0; k < na; ++k) p.affine.push_back(read_double("an affine transform value"));
    } else {
      // msh 2.2: an optional line "Affine" and 16 values.
      const std::size_t save = pos_, save_line = line_;
      if (next() == "Affine") {
        for (int k = 0; k < 16; ++k) p.affine.push_back(read_double("an affine transform value"));
      } else {
        pos_ = save;
        line_ = save_line;
      }
    }
    const std::size_t pairs = read_count("the number of periodic node pairs", 2);
    p.nodes.reserve(2 * pairs);
    for (std::size_t k = 0; k < 2 * pairs; ++k) {
      const std::uint64_t v = read_u64("a node tag of a periodic pair");
      std::uint32_t idx = 0;
      if (!nodes_.find(v, idx))
        fail(fmt::format("the $Periodic correspondence of entity {} (dimension {}) names node {}, which is not in $Nodes",
                         p.tag, p.dim, v));
      p.nodes.push_back(static_cast<std::size_t>(v));
    }
    file_.periodic.push_back(std::move(p));
  }
  expect_end();
}

// The text between double quotes, on the same line (physical names, string tags of views).
std::string Parser::read_quoted(const char* what) {
  while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  // Strings of views start on a line of their own.
  while (pos_ < text_.size() && is_space(text_[pos_])) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
  tok_line_ = line_;
  if (pos_ >= text_.size() || text_[pos_] != '"') {
    const std::size_t save = pos_;
    const std::string_view t = next();
    pos_ = save;
    fail_expected(what, t);
  }
  const std::size_t start = pos_ + 1;
  std::size_t end = start;
  while (end < text_.size() && text_[end] != '"' && text_[end] != '\n') ++end;
  if (end >= text_.size() || text_[end] != '"') fail(fmt::format("{} has no closing double quote on its line", what));
  pos_ = end + 1;
  return std::string(text_.substr(start, end - start));
}

void Parser::parse_appended_format() {
  // Gmsh writes a view appended to a mesh file after a $MeshFormat of its own.
  const std::size_t at = tok_line_;
  const int major = file_.version_major, minor = file_.version_minor;
  parse_mesh_format();
  if (file_.version_major != major || file_.version_minor != minor)
    fail_at(at, fmt::format("a second $MeshFormat says version {}.{}, the first {}.{} (one file, one format)",
                            file_.version_major, file_.version_minor, major, minor));
  if (pending_appended_)
    fail_at(appended_line_, "the $MeshFormat here starts an appended part with no view after it");
  after_mesh_ = true;
  pending_appended_ = true;
  pending_mesh_ = false;
  appended_line_ = at;
  repeated_.clear();
}

std::size_t Parser::find_end(std::string_view header, std::size_t start_line) {
  const std::string end = "$End" + std::string(header.substr(1));
  std::size_t from = pos_;
  for (;;) {
    const std::size_t at = text_.find(end, from);
    if (at == std::string_view::npos)
      fail_at(start_line, fmt::format("the {} section has no {} (is the file truncated?)", show(header), show(end)));
    const std::size_t after = at + end.size();
    if ((at == 0 || is_space(text_[at - 1])) && (after == text_.size() || is_space(text_[after]))) return at;
    from = at + 1;
  }
}

// Coordinates of a mesh Gmsh writes again after an appended $MeshFormat: Gmsh prints 16
// significant digits, which may differ from the shortest exact form in the last one.
bool same_coordinate(double a, double b) { return a == b || std::abs(a - b) <= 1e-14 * std::max(std::abs(a), std::abs(b)); }

void Parser::compare_with_first(std::string_view header, std::size_t header_at) {
  (void)header_at;
  const std::size_t start_line = tok_line_;
  const std::string name(header);
  if (!repeated_.insert(name).second) fail(fmt::format("a second {} section after the $MeshFormat at line {}", name, appended_line_));
  if (!first_text_.count(name))
    fail(fmt::format("the mesh repeated after the $MeshFormat at line {} has a {} section the first mesh has not "
                     "(quadlasso reads one mesh a file)",
                     appended_line_, name));
  // The repeated section is read on its own and compared with the first one's content: Gmsh
  // writes the same mesh with other spacing and number formatting.
  Parser sub(text_, name_);
  sub.pos_ = pos_;
  sub.line_ = line_;
  sub.tok_line_ = tok_line_;
  sub.section_ = name;
  sub.file_.version_major = file_.version_major;
  sub.file_.version_minor = file_.version_minor;
  const bool v41 = file_.version_major == 4;
  const auto differs = [&](const std::string& what) {
    fail_at(start_line, fmt::format("the {} section after the $MeshFormat at line {} differs from the first one ({}): what "
                                    "follows belongs to another mesh (quadlasso reads one mesh a file)",
                                    name, appended_line_, what));
  };
  if (name == "$PhysicalNames") {
    sub.parse_physical_names();
    const auto& a = file_.physical_names;
    const auto& b = sub.file_.physical_names;
    if (a.size() != b.size()) differs("another number of names");
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].dim != b[i].dim || a[i].tag != b[i].tag || a[i].name != b[i].name) differs("another physical name");
  } else if (name == "$Entities") {
    sub.parse_entities41();
    const auto& a = file_.entities;
    const auto& b = sub.file_.entities;
    if (a.size() != b.size()) differs("another number of entities");
    std::map<std::pair<int, int>, const MshEntity*> by_key;
    for (const MshEntity& e : a) by_key[{e.dim, e.tag}] = &e;
    for (const MshEntity& e : b) {
      const auto it = by_key.find({e.dim, e.tag});
      if (it == by_key.end()) differs(fmt::format("entity {} of dimension {}", e.tag, e.dim));
      const MshEntity& f = *it->second;
      bool same = f.physicals == e.physicals && f.bounding == e.bounding;
      for (std::size_t k = 0; k < 6; ++k) same = same && same_coordinate(f.box[k], e.box[k]);
      if (!same) differs(fmt::format("entity {} of dimension {}", e.tag, e.dim));
    }
  } else if (name == "$Nodes") {
    v41 ? sub.parse_nodes41() : sub.parse_nodes22();
    // Where the first mesh's node number i is: block starts.
    std::vector<std::size_t> starts;
    std::size_t total = 0;
    for (const MshNodeBlock& b : file_.node_blocks) {
      starts.push_back(total);
      total += b.tags.size();
    }
    if (sub.file_.node_count() != total) differs("another number of nodes");
    for (const MshNodeBlock& b : sub.file_.node_blocks) {
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        std::uint32_t idx = 0;
        if (!nodes_.find(b.tags[i], idx)) differs(fmt::format("node {}", b.tags[i]));
        const std::size_t bi = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), idx) - starts.begin()) - 1;
        const MshNodeBlock& a = file_.node_blocks[bi];
        const std::size_t k = idx - starts[bi];
        bool same = a.dim == b.dim && a.tag == b.tag && a.parametric == b.parametric;
        for (std::size_t c = 0; c < 3 && same; ++c) same = same_coordinate(a.xyz[3 * k + c], b.xyz[3 * i + c]);
        const std::size_t npar = a.parametric && a.dim > 0 ? static_cast<std::size_t>(a.dim) : 0;
        for (std::size_t c = 0; c < npar && same; ++c) same = same_coordinate(a.uvw[npar * k + c], b.uvw[npar * i + c]);
        if (!same) differs(fmt::format("node {}", b.tags[i]));
      }
    }
  } else if (name == "$Periodic") {
    sub.seen_nodes_ = true;
    sub.nodes_ = nodes_;
    sub.parse_periodic();
    const auto& a = file_.periodic;
    const auto& b = sub.file_.periodic;
    if (a.size() != b.size()) differs("another number of periodic entities");
    for (std::size_t i = 0; i < a.size(); ++i) {
      bool same = a[i].dim == b[i].dim && a[i].tag == b[i].tag && a[i].master == b[i].master && a[i].nodes == b[i].nodes &&
                  a[i].affine.size() == b[i].affine.size();
      for (std::size_t k = 0; same && k < a[i].affine.size(); ++k) same = same_coordinate(a[i].affine[k], b[i].affine[k]);
      if (!same) differs(fmt::format("periodic entity {} of dimension {}", a[i].tag, a[i].dim));
    }
  } else {  // $Elements
    sub.seen_nodes_ = true;
    sub.nodes_ = nodes_;
    v41 ? sub.parse_elements41() : sub.parse_elements22();
    if (sub.file_.element_count() != file_.element_count()) differs("another number of elements");
    std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::size_t>, SeededHash> at;
    at.reserve(file_.element_count());
    for (std::size_t bi = 0; bi < file_.element_blocks.size(); ++bi) {
      const MshElementBlock& a = file_.element_blocks[bi];
      for (std::size_t i = 0; i < a.tags.size(); ++i) at.emplace(a.tags[i], std::make_pair(static_cast<std::uint32_t>(bi), i));
    }
    for (const MshElementBlock& b : sub.file_.element_blocks) {
      const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(b.type));
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        const auto it = at.find(b.tags[i]);
        if (it == at.end()) differs(fmt::format("element {}", b.tags[i]));
        const MshElementBlock& a = file_.element_blocks[it->second.first];
        const std::size_t k = it->second.second;
        if (a.type != b.type || a.dim != b.dim || a.tag != b.tag ||
            !std::equal(a.nodes.begin() + static_cast<std::ptrdiff_t>(per * k), a.nodes.begin() + static_cast<std::ptrdiff_t>(per * k + per),
                        b.nodes.begin() + static_cast<std::ptrdiff_t>(per * i)))
          differs(fmt::format("element {}", b.tags[i]));
      }
    }
  }
  pos_ = sub.pos_;
  line_ = sub.line_;
  tok_line_ = sub.tok_line_;
  pending_mesh_ = true;
}

void Parser::parse_view(std::string_view header) {
  view_line_.push_back(tok_line_);
  MshView v;
  v.kind = header == "$NodeData"      ? MshView::Kind::node_data
           : header == "$ElementData" ? MshView::Kind::element_data
                                      : MshView::Kind::element_node_data;
  const std::size_t ns = read_count("the number of string tags", 1);
  for (std::size_t i = 0; i < ns; ++i) v.string_tags.push_back(read_quoted("a quoted string tag"));
  const std::size_t nr = read_count("the number of real tags", 1);
  for (std::size_t i = 0; i < nr; ++i) v.real_tags.push_back(read_double("a real tag"));
  const std::size_t ni = read_count("the number of integer tags", 1);
  for (std::size_t i = 0; i < ni; ++i) {
    const std::string_view t = next();
    std::int64_t x = 0;
    if (!parse_i64(t, x)) fail_expected("an integer tag", t);
    v.int_tags.push_back(static_cast<long long>(x));
  }
  if (ni < 3)
    fail(fmt::format("{} has {} integer tags; a view needs 3 (time step, number of components, number of entries)", section_,
                     ni));
  const long long components = v.int_tags[1], entries = v.int_tags[2];
  const std::size_t left = text_.size() - pos_;
  if (components < 1 || static_cast<unsigned long long>(components) > left / 2)
    fail(fmt::format("{} has {} components per value, which is not a positive number this file can hold", section_, components));
  if (entries < 0) fail(fmt::format("{} announces {} entries", section_, entries));
  v.components = static_cast<int>(components);
  const bool per_node = v.kind == MshView::Kind::element_node_data;
  // An entry is a tag and `components` values (element-node data: and a node count), each a token.
  const std::uint64_t tokens = static_cast<std::uint64_t>(components) + (per_node ? 2 : 1);
  if (static_cast<unsigned long long>(entries) > left / (2 * tokens))
    fail(fmt::format("{} announces {} entries, more than the remaining {} bytes of the file can hold", section_, entries, left));
  const std::size_t n = static_cast<std::size_t>(entries);
  v.tags.reserve(n);
  if (per_node) v.nodes_per_element.reserve(n);
  else v.values.reserve(n * static_cast<std::size_t>(components));
  const char* what = v.kind == MshView::Kind::node_data ? "a node tag" : "an element tag";
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t tag = read_u64(what);
    if (tag == 0) fail(fmt::format("{} 0 is not allowed in {} (tags start at 1)", what, section_));
    v.tags.push_back(static_cast<std::size_t>(tag));
    std::size_t count = v.components;
    if (per_node) {
      const int npe = read_int("the number of nodes of an element");
      if (npe < 1 || static_cast<std::uint64_t>(npe) * static_cast<std::uint64_t>(components) > (text_.size() - pos_) / 2)
        fail(fmt::format("element {} has {} nodes in {}, not a positive number this file can hold", tag, npe, section_));
      v.nodes_per_element.push_back(npe);
      count *= static_cast<std::size_t>(npe);
    }
    for (std::size_t k = 0; k < count; ++k) v.values.push_back(read_double("a value of a view"));
  }
  expect_end();
  v.appended = pending_appended_;
  v.appended_mesh = pending_mesh_;
  pending_appended_ = pending_mesh_ = false;
  after_mesh_ = true;
  file_.views.push_back(std::move(v));
}

// Every view names nodes or elements of the mesh, each once; element-node data has as many nodes
// per element as the element. In msh 2.2, an element's repeated lines (one per physical group)
// carry the same values, and only the first one is kept.
void Parser::check_views() {
  for (std::size_t vi = 0; vi < file_.views.size(); ++vi) {
    MshView& v = file_.views[vi];
    const std::string name = fmt::format("{}:{}: view \"{}\" ({} number {})", name_, view_line_[vi], v.name(), v.section(), vi + 1);
    const bool node_view = v.kind == MshView::Kind::node_data;
    const bool per_node = v.kind == MshView::Kind::element_node_data;
    // Where each entry's values start.
    std::vector<std::size_t> first(v.tags.size() + 1, 0);
    for (std::size_t i = 0; i < v.tags.size(); ++i)
      first[i + 1] = first[i] + static_cast<std::size_t>(v.components) *
                                    (per_node ? static_cast<std::size_t>(v.nodes_per_element[i]) : 1);
    TagIndex seen(dense_limit_for(v.tags.size()));
    std::vector<std::uint8_t> drop(v.tags.size(), 0);
    bool any_drop = false;
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      const std::uint64_t tag = v.tags[i];
      std::uint32_t idx = 0;
      if (node_view) {
        if (!nodes_.find(tag, idx)) throw InputError(fmt::format("{} has a value for node {}, which is not in $Nodes", name, tag));
      } else if (!elements_.find(tag, idx)) {
        const auto copy = copy_of_.find(tag);
        if (copy == copy_of_.end())
          throw InputError(fmt::format("{} has a value for element {}, which is not in $Elements", name, tag));
        // A repeated line of a 2.2 element: it must say what the element's own line says.
        std::uint32_t at = 0;
        if (!seen.find(copy->second, at) ||
            !std::equal(v.values.begin() + static_cast<std::ptrdiff_t>(first[i]),
                        v.values.begin() + static_cast<std::ptrdiff_t>(first[i + 1]),
                        v.values.begin() + static_cast<std::ptrdiff_t>(first[at]),
                        v.values.begin() + static_cast<std::ptrdiff_t>(first[at + 1])) ||
            (per_node && v.nodes_per_element[i] != v.nodes_per_element[at]))
          throw InputError(fmt::format("{} gives element {} and its repeated line {} (msh 2.2, one line per physical "
                                       "group) different values",
                                       name, copy->second, tag));
        drop[i] = 1;
        any_drop = true;
        continue;
      } else if (per_node) {
        const int nodes = msh_nodes_per_element(file_.element_blocks[idx].type);
        if (v.nodes_per_element[i] != nodes)
          throw InputError(fmt::format("{} gives element {} values at {} nodes, but it has {}", name, tag,
                                       v.nodes_per_element[i], nodes));
      }
      if (!seen.insert(tag, static_cast<std::uint32_t>(i)))
        throw InputError(fmt::format("{} has two values for {} {}", name, node_view ? "node" : "element", tag));
    }
    if (!any_drop) continue;
    std::size_t out = 0, out_value = 0;
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      if (drop[i]) continue;
      v.tags[out] = v.tags[i];
      if (per_node) v.nodes_per_element[out] = v.nodes_per_element[i];
      for (std::size_t k = first[i]; k < first[i + 1]; ++k) v.values[out_value++] = v.values[k];
      ++out;
    }
    v.tags.resize(out);
    if (per_node) v.nodes_per_element.resize(out);
    v.values.resize(out_value);
  }
}

void Parser::parse_physical_names() {
  const std::size_t n = read_count("the number of physical names", 3);
  file_.physical_names.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    MshPhysicalName p;
    p.dim = read_int("the dimension of a physical name");
    if (p.dim < 0 || p.dim > 3) fail(fmt::format("physical name dimension {} is not 0, 1, 2 or 3", p.dim));
    p.tag = read_int("a physical tag");
    p.name = read_quoted("a quoted physical name");
    file_.physical_names.push_back(std::move(p));
  }
  expect_end();
}

void Parser::parse_entities41() {
  std::array<std::size_t, 4> count{};
  static const char* const kCountWhat[4] = {"the number of points", "the number of curves", "the number of surfaces",
                                            "the number of volumes"};
  for (int d = 0; d < 4; ++d) count[d] = read_count(kCountWhat[d], d == 0 ? 5 : 9);
  const std::size_t left = text_.size() - pos_;
  if (count[0] * 10 + (count[1] + count[2] + count[3]) * 18 > left)
    fail(fmt::format("the entity counts in $Entities are more than the remaining {} bytes of the file can hold", left));
  file_.entities.reserve(count[0] + count[1] + count[2] + count[3]);
  std::set<std::pair<int, int>> seen;
  for (int d = 0; d < 4; ++d) {
    for (std::size_t i = 0; i < count[d]; ++i) {
      MshEntity e;
      e.dim = d;
      e.tag = read_int("an entity tag");
      if (!seen.insert({d, e.tag}).second)
        fail(fmt::format("entity of dimension {} with tag {} is listed twice", d, e.tag));
      if (d == 0) {
        for (int k = 0; k < 3; ++k) e.box[k] = e.box[k + 3] = read_double("a point coordinate", Range::clamp);
      } else {
        for (int k = 0; k < 6; ++k) e.box[k] = read_double("a bounding box coordinate", Range::clamp);
      }
      const std::size_t np = read_count("the number of physical tags", 1);
      e.physicals.reserve(np);
      for (std::size_t k = 0; k < np; ++k) e.physicals.push_back(read_int("a physical tag"));
      if (d > 0) {
        const std::size_t nb = read_count("the number of bounding entities", 1);
        e.bounding.reserve(nb);
        for (std::size_t k = 0; k < nb; ++k) e.bounding.push_back(read_int("a bounding entity tag"));
      }
      file_.entities.push_back(std::move(e));
    }
  }
  expect_end();
}

void Parser::parse_nodes41() {
  const std::size_t nblocks = read_count("the number of node blocks", 4);
  const std::size_t header_line = tok_line_;
  const std::size_t nnodes = read_count("a node count", 4);
  if (nnodes >= std::numeric_limits<std::uint32_t>::max()) fail("too many nodes");
  const std::uint64_t min_tag = read_u64("the smallest node tag");
  const std::uint64_t max_tag = read_u64("the largest node tag");
  nodes_ = TagIndex(std::min(max_tag + 1 > max_tag ? max_tag + 1 : max_tag, dense_limit_for(nnodes)));
  if (nnodes > 0) nodes_.reserve(max_tag + 1);
  file_.node_blocks.reserve(std::min<std::size_t>(nblocks, 1 << 16));
  std::size_t total = 0;
  for (std::size_t b = 0; b < nblocks; ++b) {
    MshNodeBlock blk;
    blk.dim = read_int("the dimension of a node block");
    if (blk.dim < 0 || blk.dim > 3) fail(fmt::format("node block dimension {} is not 0, 1, 2 or 3", blk.dim));
    const std::size_t block_line = tok_line_;
    blk.tag = read_int("the entity tag of a node block");
    const int parametric = read_int("the parametric flag of a node block (0 or 1)");
    if (parametric != 0 && parametric != 1) fail(fmt::format("parametric flag {} is not 0 or 1", parametric));
    blk.parametric = parametric == 1;
    const std::size_t n = read_count("the number of nodes of a block", 4);
    if (n > nnodes - total)
      fail_at(block_line, fmt::format("the node blocks hold more nodes than the {} announced by the $Nodes header "
                                      "at line {}",
                                      nnodes, header_line));
    const int npar = blk.parametric ? blk.dim : 0;
    reserve_large(blk.tags, n);
    reserve_large(blk.xyz, 3 * n);
    reserve_large(blk.uvw, static_cast<std::size_t>(npar) * n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t tag = read_u64("a node tag");
      if (tag == 0) fail("node tag 0 is not allowed (tags start at 1)");
      if (tag < min_tag || tag > max_tag)
        fail(fmt::format("node tag {} is outside the range {}..{} given by the $Nodes header", tag, min_tag, max_tag));
      if (!nodes_.insert(tag, static_cast<std::uint32_t>(total + i)))
        fail(fmt::format("node tag {} is used twice", tag));
      blk.tags.push_back(static_cast<std::size_t>(tag));
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) blk.xyz.push_back(read_double("a node coordinate"));
      for (int k = 0; k < npar; ++k) blk.uvw.push_back(read_double("a parametric coordinate"));
    }
    total += n;
    file_.node_blocks.push_back(std::move(blk));
  }
  if (total != nnodes)
    fail_at(header_line, fmt::format("the $Nodes header announces {} nodes but its blocks hold {}", nnodes, total));
  expect_end();
}

void Parser::parse_elements41() {
  const std::size_t nblocks = read_count("the number of element blocks", 4);
  const std::size_t header_line = tok_line_;
  const std::size_t nelems = read_count("an element count", 2);
  const std::uint64_t min_tag = read_u64("the smallest element tag");
  const std::uint64_t max_tag = read_u64("the largest element tag");
  if (nelems > 0 && !seen_nodes_) fail_at(header_line, "$Elements comes before $Nodes");
  elements_ = TagIndex(std::min(max_tag + 1 > max_tag ? max_tag + 1 : max_tag, dense_limit_for(nelems)));
  TagIndex& seen = elements_;
  if (nelems > 0) seen.reserve(max_tag + 1);
  file_.element_blocks.reserve(std::min<std::size_t>(nblocks, 1 << 16));
  std::size_t total = 0;
  for (std::size_t b = 0; b < nblocks; ++b) {
    MshElementBlock blk;
    blk.dim = read_int("the dimension of an element block");
    if (blk.dim < 0 || blk.dim > 3) fail(fmt::format("element block dimension {} is not 0, 1, 2 or 3", blk.dim));
    const std::size_t block_line = tok_line_;
    blk.tag = read_int("the entity tag of an element block");
    blk.type = read_int("an element type");
    const int per = msh_nodes_per_element(blk.type);
    if (per == 0) fail(fmt::format("unknown element type {}", blk.type));
    if (msh_element_dim(blk.type) != blk.dim)
      fail(fmt::format("element type {} ({}) cannot be in a block of dimension {}", blk.type,
                       msh_element_name(blk.type), blk.dim));
    const std::size_t n = read_count("the number of elements of a block", 1 + static_cast<std::size_t>(per));
    if (n > nelems - total)
      fail_at(block_line, fmt::format("the element blocks hold more elements than the {} announced by the $Elements "
                                      "header at line {}",
                                      nelems, header_line));
    reserve_large(blk.tags, n);
    reserve_large(blk.nodes, n * static_cast<std::size_t>(per));
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t tag = read_u64("an element tag");
      if (tag == 0) fail("element tag 0 is not allowed (tags start at 1)");
      if (tag < min_tag || tag > max_tag)
        fail(fmt::format("element tag {} is outside the range {}..{} given by the $Elements header", tag, min_tag,
                         max_tag));
      if (!seen.insert(tag, static_cast<std::uint32_t>(file_.element_blocks.size())))
        fail(fmt::format("element tag {} is used twice", tag));
      blk.tags.push_back(static_cast<std::size_t>(tag));
      for (int k = 0; k < per; ++k) {
        const std::uint64_t v = read_u64("a node tag of an element");
        std::uint32_t idx = 0;
        if (!nodes_.find(v, idx)) fail(fmt::format("element {} refers to node {}, which is not in $Nodes", tag, v));
        blk.nodes.push_back(static_cast<std::size_t>(v));
      }
    }
    total += n;
    file_.element_blocks.push_back(std::move(blk));
  }
  if (total != nelems)
    fail_at(header_line,
            fmt::format("the $Elements header announces {} elements but its blocks hold {}", nelems, total));
  expect_end();
}

void Parser::parse_nodes22() {
  const std::size_t n = read_count("a node count", 4);
  if (n >= std::numeric_limits<std::uint32_t>::max()) fail("too many nodes");
  nodes_ = TagIndex(dense_limit_for(n));
  nodes_.reserve(n + 1);
  MshNodeBlock blk;
  blk.dim = -1;
  blk.tag = -1;
  reserve_large(blk.tags, n);
  reserve_large(blk.xyz, 3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t tag = read_u64("a node tag");
    if (tag == 0) fail("node tag 0 is not allowed (tags start at 1)");
    if (!nodes_.insert(tag, static_cast<std::uint32_t>(i))) fail(fmt::format("node tag {} is used twice", tag));
    blk.tags.push_back(static_cast<std::size_t>(tag));
    for (int k = 0; k < 3; ++k) blk.xyz.push_back(read_double("a node coordinate"));
  }
  // A 2.2 file's nodes are not classified on entities: they are one block.
  if (n > 0) file_.node_blocks.push_back(std::move(blk));
  expect_end();
}

void Parser::parse_elements22() {
  const std::size_t n = read_count("an element count", 4);
  const std::size_t header_line = tok_line_;
  if (n > 0 && !seen_nodes_) fail_at(header_line, "$Elements comes before $Nodes");
  elements_ = TagIndex(dense_limit_for(n));
  TagIndex& seen = elements_;
  seen.reserve(n + 1);

  // Block sizes are not announced in 2.2, and a block may be interleaved with others. Elements
  // are staged in file order in arrays sized from the line count and the bytes left (address
  // space only: pages never written are never touched), then moved into blocks of exact size, so
  // a big block is never copied over and over while it grows.
  std::vector<std::size_t> staged_tags;
  std::vector<std::uint32_t> staged_block;
  std::vector<std::size_t> staged_nodes;
  reserve_large(staged_tags, n);
  reserve_large(staged_block, n);
  reserve_large(staged_nodes, (text_.size() - pos_) / 2);
  std::vector<std::size_t> block_size;

  struct Target {
    std::uint32_t block;
    DerivedEntity* entity;
  };
  // Element blocks by (elementary tag, type), in order of first appearance.
  std::unordered_map<std::uint64_t, Target, SeededHash> blocks;
  auto key_of = [](int elementary, int type) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(elementary)) << 32) | static_cast<std::uint32_t>(type);
  };
  std::uint64_t last_key = 0;
  Target last{0, nullptr};
  bool have_last = false;

  // The previous line's element, to merge the lines Gmsh writes once per physical group.
  bool prev_valid = false;
  int prev_type = 0, prev_elementary = 0;
  PhysicalSet prev_physicals;

  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t tag = read_u64("an element tag");
    if (tag == 0) fail("element tag 0 is not allowed (tags start at 1)");
    const int type = read_int("an element type");
    const int per = msh_nodes_per_element(type);
    if (per == 0) fail(fmt::format("unknown element type {}", type));
    const std::size_t ntags = read_count("the number of tags of an element", 1);
    int physical = 0, elementary = 0;
    for (std::size_t k = 0; k < ntags; ++k) {
      // Tags beyond the second are partitions, which are not kept.
      const int t = read_int("an element tag (physical, elementary or partition)");
      if (k == 0) physical = t;
      if (k == 1) elementary = t;
    }
    const std::size_t first_node = staged_nodes.size();
    for (int k = 0; k < per; ++k) {
      const std::uint64_t v = read_u64("a node tag of an element");
      std::uint32_t idx = 0;
      if (!nodes_.find(v, idx)) fail(fmt::format("element {} refers to node {}, which is not in $Nodes", tag, v));
      staged_nodes.push_back(static_cast<std::size_t>(v));
    }

    // Gmsh writes an element once per physical group of its entity, on consecutive lines with
    // consecutive numbers and differing only in the physical tag: merge those back. The same
    // element listed again with the same (or no) physical tag is a real duplicate and is kept.
    if (prev_valid && physical != 0 && !prev_physicals.empty() && type == prev_type && elementary == prev_elementary &&
        !prev_physicals.contains(physical)) {
      const auto line_nodes = staged_nodes.begin() + static_cast<std::ptrdiff_t>(first_node);
      const auto prev_nodes = line_nodes - per;
      if (std::equal(line_nodes, staged_nodes.end(), prev_nodes)) {
        staged_nodes.resize(first_node);
        prev_physicals.insert(physical);
        last.entity->physicals.insert(physical);
        if (tag != staged_tags.back()) copy_of_.emplace(tag, staged_tags.back());
        continue;
      }
    }

    const std::uint64_t key = key_of(elementary, type);
    if (!have_last || key != last_key) {
      auto it = blocks.find(key);
      if (it == blocks.end()) {
        const int dim = msh_element_dim(type);
        MshElementBlock blk;
        blk.dim = dim;
        blk.tag = elementary;
        blk.type = type;
        file_.element_blocks.push_back(std::move(blk));
        block_size.push_back(0);
        const Target t{static_cast<std::uint32_t>(file_.element_blocks.size() - 1), &derived_[{dim, elementary}]};
        it = blocks.emplace(key, t).first;
      }
      last = it->second;
      last_key = key;
      have_last = true;
    }
    if (!seen.insert(tag, last.block)) fail(fmt::format("element tag {} is used twice", tag));
    if (physical != 0) last.entity->physicals.insert(physical);
    prev_valid = true;
    prev_type = type;
    prev_elementary = elementary;
    prev_physicals.clear();
    if (physical != 0) prev_physicals.insert(physical);
    staged_tags.push_back(static_cast<std::size_t>(tag));
    staged_block.push_back(last.block);
    ++block_size[last.block];
  }
  expect_end();

  std::vector<std::size_t> block_per(file_.element_blocks.size());
  for (std::size_t b = 0; b < file_.element_blocks.size(); ++b) {
    MshElementBlock& blk = file_.element_blocks[b];
    block_per[b] = static_cast<std::size_t>(msh_nodes_per_element(blk.type));
    reserve_large(blk.tags, block_size[b]);
    reserve_large(blk.nodes, block_size[b] * block_per[b]);
  }
  const std::size_t* from = staged_nodes.data();
  for (std::size_t k = 0; k < staged_tags.size(); ++k) {
    MshElementBlock& blk = file_.element_blocks[staged_block[k]];
    const std::size_t per = block_per[staged_block[k]];
    blk.tags.push_back(staged_tags[k]);
    blk.nodes.insert(blk.nodes.end(), from, from + per);
    from += per;
  }
}

void Parser::finish22() {
  // Bounding boxes of the derived entities, from the nodes of their elements.
  if (!file_.element_blocks.empty()) {
    const MshNodeBlock& nb = file_.node_blocks.front();
    for (const MshElementBlock& b : file_.element_blocks) {
      DerivedEntity& e = derived_[{b.dim, b.tag}];
      for (std::size_t v : b.nodes) {
        std::uint32_t idx = 0;
        nodes_.find(v, idx);  // every element node was checked when it was read
        for (int k = 0; k < 3; ++k) {
          const double x = nb.xyz[3 * static_cast<std::size_t>(idx) + static_cast<std::size_t>(k)];
          e.box[static_cast<std::size_t>(k)] = std::min(e.box[static_cast<std::size_t>(k)], x);
          e.box[static_cast<std::size_t>(k) + 3] = std::max(e.box[static_cast<std::size_t>(k) + 3], x);
        }
      }
    }
  }
  file_.entities.reserve(derived_.size());
  for (auto& [key, d] : derived_) {
    MshEntity e;
    e.dim = key.first;
    e.tag = key.second;
    e.box = d.box;
    e.physicals = d.physicals.take();
    file_.entities.push_back(std::move(e));
  }
}

void Parser::keep_raw_section(std::string_view header) {
  const std::size_t start_line = tok_line_;
  const std::size_t at = find_end(header, start_line);
  const std::size_t after = at + 4 + header.size() - 1;
  MshRawSection r;
  r.name = std::string(header);
  r.body = std::string(text_.substr(pos_, at - pos_));
  if (after_mesh_) {
    r.view = static_cast<int>(file_.views.size());
  } else {
    r.view = -1;
    r.after = last_section_;
  }
  line_ += static_cast<std::size_t>(std::count(text_.begin() + static_cast<std::ptrdiff_t>(pos_),
                                               text_.begin() + static_cast<std::ptrdiff_t>(after), '\n'));
  pos_ = after;
  file_.raw_sections.push_back(std::move(r));
}

}  // namespace

MshFile parse_msh(std::string_view text, const std::string& name) { return Parser(text, name).parse(); }

namespace {

[[noreturn]] void cannot_read(const std::string& path) {
  throw InputError(fmt::format("cannot read {}: {}", path, std::strerror(errno)), ExitCode::input_missing);
}

//! Reads until end of file, appending to `text`.
void read_rest(int fd, const std::string& path, std::string& text) {
  std::array<char, 1 << 16> chunk{};
  for (;;) {
    const ssize_t r = ::read(fd, chunk.data(), chunk.size());
    if (r < 0) {
      if (errno == EINTR) continue;
      cannot_read(path);
    }
    if (r == 0) return;
    text.append(chunk.data(), static_cast<std::size_t>(r));
  }
}

//! Anonymous memory for the file's bytes, with transparent huge pages where the kernel offers
//! them (see reserve_large). (The file itself is not mapped: a file truncated while mapped would
//! kill the process with SIGBUS.)
class ReadBuffer {
 public:
  explicit ReadBuffer(std::size_t size) : size_(size) {
    void* p = ::mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) return;
    data_ = static_cast<char*>(p);
    ::madvise(p, size_, MADV_HUGEPAGE);
  }
  ReadBuffer(const ReadBuffer&) = delete;
  ReadBuffer& operator=(const ReadBuffer&) = delete;
  ~ReadBuffer() {
    if (data_) ::munmap(data_, size_);
  }
  char* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  std::size_t size_;
  char* data_ = nullptr;
};

}  // namespace

MshFile read_msh(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) cannot_read(path);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) cannot_read(path);
  if (S_ISDIR(st.st_mode))
    throw InputError(fmt::format("cannot read {}: it is a folder", path), ExitCode::input_missing);

  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    // One byte more than the size, to notice a file that grew since fstat.
    ReadBuffer buf(static_cast<std::size_t>(st.st_size) + 1);
    if (buf.data()) {
      std::size_t got = 0;
      while (got < buf.size()) {
        const ssize_t r = ::read(fd, buf.data() + got, buf.size() - got);
        if (r < 0) {
          if (errno == EINTR) continue;
          cannot_read(path);
        }
        if (r == 0) break;
        got += static_cast<std::size_t>(r);
      }
      if (got < buf.size()) return parse_msh(std::string_view(buf.data(), got), path);
      std::string text(buf.data(), got);
      read_rest(fd, path, text);
      return parse_msh(text, path);
    }
  }
  // Pipes, special files, or no memory for the mapping: plain reads.
  std::string text;
  read_rest(fd, path, text);
  return parse_msh(text, path);
}

}  // namespace quadlasso
