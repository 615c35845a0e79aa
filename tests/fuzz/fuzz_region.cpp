// libFuzzer target: region specifications (parse_region) against a fixed small mesh with
// physical groups, including the element-tag files of `elements:FILE`.
//
// Input: the first line is the specification; the bytes after the first line break, when there
// is one, are the content of an elements file, and `@` in the specification stands for that
// file's path. A specification that would read any other file is left out (it could name an
// endless one such as /dev/zero). Any input must give a non-empty region or a SpecError.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "fuzz_support.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/quad_mesh.h"

using namespace quadlasso;

namespace {

// A 6 x 4 grid of unit quads on two surfaces (x < 3 is surface 1, the rest surface 2).
const QuadMesh& mesh() {
  static const QuadMesh m = [] {
    QuadMesh g;
    const int nx = 6, ny = 4;
    std::vector<Node> v;
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) v.push_back(g.add_node(Vec3(i, j, 0), static_cast<std::size_t>(v.size() + 1)));
    std::size_t tag = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int a = j * (nx + 1) + i;
        g.add_quad({v[a], v[a + 1], v[a + nx + 2], v[a + nx + 1]}, i < 3 ? 1 : 2, ++tag);
      }
    g.finalize();
    return g;
  }();
  return m;
}

const RegionContext& context() {
  static const RegionContext c = [] {
    RegionContext ctx;
    ctx.physical_by_name = {{"left", 10}, {"all", 11}, {"7", 12}};
    ctx.physical_surfaces = {{10, {1}}, {11, {1, 2}}, {12, {2}}};
    return ctx;
  }();
  return c;
}

const std::string& elements_path() {
  static const std::string p = [] {
    const char* tmp = std::getenv("TMPDIR");
    return std::string(tmp && *tmp ? tmp : "/tmp") + "/quadlasso-fuzz-region-" + std::to_string(::getpid()) + ".txt";
  }();
  static const bool cleanup = [] { return std::atexit([] { std::remove(p.c_str()); }) == 0; }();
  (void)cleanup;
  return p;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Whether every `elements:` part of the specification names the fuzzer's own file.
bool reads_only_our_file(const std::string& spec) {
  std::stringstream ss(spec);
  std::string part;
  while (std::getline(ss, part, '+')) {
    const std::string p = trim(part);
    const auto colon = p.find(':');
    if (colon == std::string::npos) continue;
    if (trim(p.substr(0, colon)) == "elements" && trim(p.substr(colon + 1)) != elements_path()) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return -1;
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto nl = input.find('\n');
  std::string spec = input.substr(0, nl);
  for (std::size_t at = spec.find('@'); at != std::string::npos; at = spec.find('@', at + elements_path().size()))
    spec.replace(at, 1, elements_path());
  if (!reads_only_our_file(spec)) return -1;
  {
    std::ofstream f(elements_path(), std::ios::binary | std::ios::trunc);
    if (nl != std::string::npos) f << input.substr(nl + 1);
  }
  try {
    const Region r = parse_region(spec, mesh(), context());
    if (r.count() == 0) fuzz::bug("parse_region returned an empty region (documented: never)");
    if (r.in.size() != mesh().quad_capacity()) fuzz::bug("parse_region returned a region of the wrong size");
  } catch (const SpecError&) {
  } catch (const std::exception& e) {
    fuzz::bug("parse_region threw something other than a SpecError:", e.what());
  }
  return 0;
}
