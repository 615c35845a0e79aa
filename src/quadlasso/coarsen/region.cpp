#include "quadlasso/coarsen/region.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"

namespace quadlasso {

std::size_t Region::count() const {
  return static_cast<std::size_t>(std::count_if(in.begin(), in.end(), [](std::uint8_t f) { return f != 0; }));
}

namespace {

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<double> numbers(const std::string& spec, const std::string& body, std::size_t expected,
                            std::size_t or_expected = 0) {
  std::vector<double> v;
  std::stringstream ss(body);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    double x = 0;
    const auto* first = item.data();
    const auto* last = item.data() + item.size();
    auto [p, ec] = std::from_chars(first, last, x);
    if (item.empty() || ec != std::errc() || p != last || !std::isfinite(x))
      throw SpecError(fmt::format("region '{}': '{}' is not a number", spec, item));
    v.push_back(x);
  }
  if (v.size() != expected && (or_expected == 0 || v.size() != or_expected)) {
    if (or_expected)
      throw SpecError(fmt::format("region '{}': expected {} or {} numbers separated by commas, got {}", spec, expected,
                                  or_expected, v.size()));
    throw SpecError(fmt::format("region '{}': expected {} numbers separated by commas, got {}", spec, expected, v.size()));
  }
  return v;
}

bool parse_int(const std::string& s, long long& out) {
  const auto* last = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), last, out);
  return !s.empty() && ec == std::errc() && p == last;
}

void evaluate_one(const std::string& spec, const QuadMesh& m, const RegionContext& ctx, Region& r) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos)
    throw SpecError(fmt::format(
        "region '{}': expected KIND:VALUES with KIND box, disk, ball, physical, surface or elements", spec));
  const std::string kind = trim(spec.substr(0, colon));
  const std::string body = trim(spec.substr(colon + 1));
  auto each_quad = [&](auto pred) {
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (!m.is_deleted(q) && pred(q)) r.in[i] = 1;
    }
  };
  if (kind == "box") {
    const auto v = numbers(spec, body, 4, 6);
    if (v.size() == 4) {
      if (!(v[0] <= v[2]) || !(v[1] <= v[3]))
        throw SpecError(fmt::format("region '{}': a box is x0,y0,x1,y1 with x0 <= x1 and y0 <= y1", spec));
      each_quad([&](Quad q) {
        const Vec3 c = m.centroid(q);
        return c.x() >= v[0] && c.x() <= v[2] && c.y() >= v[1] && c.y() <= v[3];
      });
    } else {
      if (!(v[0] <= v[3]) || !(v[1] <= v[4]) || !(v[2] <= v[5]))
        throw SpecError(fmt::format(
            "region '{}': a 3-D box is x0,y0,z0,x1,y1,z1 with x0 <= x1, y0 <= y1 and z0 <= z1", spec));
      each_quad([&](Quad q) {
        const Vec3 c = m.centroid(q);
        return c.x() >= v[0] && c.x() <= v[3] && c.y() >= v[1] && c.y() <= v[4] && c.z() >= v[2] && c.z() <= v[5];
      });
    }
  } else if (kind == "ball") {
    const auto v = numbers(spec, body, 4);
    if (!(v[3] > 0)) throw SpecError(fmt::format("region '{}': the radius must be positive", spec));
    const Vec3 centre(v[0], v[1], v[2]);
    each_quad([&](Quad q) { return (m.centroid(q) - centre).squaredNorm() <= v[3] * v[3]; });
  } else if (kind == "disk") {
    const auto v = numbers(spec, body, 3);
    if (!(v[2] > 0)) throw SpecError(fmt::format("region '{}': the radius must be positive", spec));
    each_quad([&](Quad q) {
      const Vec3 c = m.centroid(q);
      const double dx = c.x() - v[0], dy = c.y() - v[1];
      return dx * dx + dy * dy <= v[2] * v[2];
    });
  } else if (kind == "surface") {
    long long tag = 0;
    if (!parse_int(body, tag)) throw SpecError(fmt::format("region '{}': '{}' is not a surface tag", spec, body));
    if (!m.surfaces().count(static_cast<int>(tag)))
      throw SpecError(fmt::format("region '{}': the mesh has no surface {}", spec, tag));
    each_quad([&](Quad q) { return m.surface(q) == tag; });
  } else if (kind == "physical") {
    long long tag = 0;
    int physical = 0;
    auto byname = ctx.physical_by_name.find(body);
    if (byname != ctx.physical_by_name.end()) {
      physical = byname->second;
    } else if (parse_int(body, tag)) {
      physical = static_cast<int>(tag);
    } else {
      std::string known;
      for (auto& [n, t] : ctx.physical_by_name) known += (known.empty() ? "" : ", ") + n;
      throw SpecError(fmt::format("region '{}': no physical surface named '{}'{}", spec, body,
                                  known.empty() ? " (the mesh has no named physical surfaces)" : " (known: " + known + ")"));
    }
    auto it = ctx.physical_surfaces.find(physical);
    if (it == ctx.physical_surfaces.end())
      throw SpecError(fmt::format("region '{}': no physical surface group {}", spec, physical));
    const std::set<int> surfaces(it->second.begin(), it->second.end());
    each_quad([&](Quad q) { return surfaces.count(m.surface(q)) > 0; });
  } else if (kind == "elements") {
    std::ifstream f(body);
    if (!f) throw SpecError(fmt::format("region '{}': cannot read {}", spec, body));
    std::set<std::size_t> tags;
    std::string line;
    int n = 0;
    while (std::getline(f, line)) {
      ++n;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      line = trim(line);
      if (line.empty()) continue;
      long long t = 0;
      if (!parse_int(line, t) || t <= 0)
        throw SpecError(fmt::format("region '{}': {}:{}: '{}' is not an element tag", spec, body, n, line));
      tags.insert(static_cast<std::size_t>(t));
    }
    each_quad([&](Quad q) { return tags.count(m.tag(q)) > 0; });
  } else {
    throw SpecError(fmt::format("region '{}': unknown kind '{}' (use box, disk, ball, physical, surface or elements)", spec, kind));
  }
}

}  // namespace

Region parse_region(const std::string& spec, const QuadMesh& m, const RegionContext& context) {
  Region r;
  r.in.assign(m.quad_capacity(), 0);
  std::stringstream ss(spec);
  std::string part;
  bool any = false;
  while (std::getline(ss, part, '+')) {
    part = trim(part);
    if (part.empty()) continue;
    any = true;
    evaluate_one(part, m, context, r);
  }
  if (!any) throw SpecError("the region specification is empty");
  if (r.count() == 0) throw SpecError(fmt::format("region '{}' selects no quads of the mesh", spec));
  return r;
}

}  // namespace quadlasso
