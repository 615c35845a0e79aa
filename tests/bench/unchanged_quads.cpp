// `quadlasso_bench_unchanged BEFORE.msh AFTER.msh`: how many quads of BEFORE are still in AFTER
// unchanged, i.e. AFTER has a quad with the same four corner coordinates, bit for bit (in any
// corner order). Prints "QUADS_BEFORE UNCHANGED" on one line. workflows/bench uses it for the
// share of untouched quads of a coarsened and of a re-meshed mesh.

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "quadlasso/io/msh_reader.h"

using namespace quadlasso;

namespace {

using Point = std::array<double, 3>;
using Key = std::array<Point, 4>;  // corners, sorted

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::size_t h = 1469598103934665603ull;
    for (const Point& p : k)
      for (double x : p) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &x, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
        h ^= h >> 29;
      }
    return h;
  }
};

std::vector<Key> quad_keys(const MshFile& f) {
  std::unordered_map<std::size_t, Point> xyz;
  xyz.reserve(f.node_count());
  for (const MshNodeBlock& b : f.node_blocks)
    for (std::size_t i = 0; i < b.tags.size(); ++i) xyz[b.tags[i]] = {b.xyz[3 * i], b.xyz[3 * i + 1], b.xyz[3 * i + 2]};
  std::vector<Key> keys;
  for (const MshElementBlock& b : f.element_blocks) {
    if (b.type != msh_quad) continue;
    for (std::size_t e = 0; e < b.tags.size(); ++e) {
      Key k;
      for (std::size_t c = 0; c < 4; ++c) k[c] = xyz.at(b.nodes[4 * e + c]);
      std::sort(k.begin(), k.end());
      keys.push_back(k);
    }
  }
  return keys;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s BEFORE.msh AFTER.msh\n", argv[0]);
    return 2;
  }
  try {
    std::vector<Key> before = quad_keys(read_msh(argv[1]));
    std::unordered_set<Key, KeyHash> after;
    {
      std::vector<Key> a = quad_keys(read_msh(argv[2]));
      after.reserve(a.size());
      after.insert(a.begin(), a.end());
    }
    std::size_t same = 0;
    for (const Key& k : before) same += after.count(k);
    std::printf("%zu %zu\n", before.size(), same);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 3;
  }
}
