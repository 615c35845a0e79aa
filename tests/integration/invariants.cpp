#include "integration/invariants.h"

#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include <fmt/format.h>

#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"

namespace quadlasso::test {

std::string InvariantReport::text() const {
  std::string s;
  for (std::size_t i = 0; i < failures.size() && i < 20; ++i) s += failures[i] + "\n";
  if (failures.size() > 20) s += fmt::format("... and {} more\n", failures.size() - 20);
  return s;
}

std::set<std::size_t> all_quad_tags(const MshDocument& doc) {
  std::set<std::size_t> all;
  for (std::size_t i = 0; i < doc.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!doc.mesh.is_deleted(q)) all.insert(doc.mesh.tag(q));
  }
  return all;
}

std::set<std::size_t> region_tags(const MshDocument& doc, const std::string& spec) {
  RegionContext ctx;
  for (const MshPhysicalName& p : doc.header.physical_names)
    if (p.dim == 2) ctx.physical_by_name[p.name] = p.tag;
  for (const MshEntity& e : doc.header.entities)
    if (e.dim == 2)
      for (int p : e.physicals) ctx.physical_surfaces[std::abs(p)].push_back(e.tag);
  const Region r = parse_region(spec, doc.mesh, ctx);
  std::set<std::size_t> tags;
  for (std::size_t i = 0; i < r.in.size(); ++i)
    if (r.in[i]) tags.insert(doc.mesh.tag(Quad(static_cast<std::uint32_t>(i))));
  return tags;
}

InvariantReport check_invariants(const MshDocument& before, const MshDocument& after,
                                 const std::set<std::size_t>& region, const InvariantOptions& opt) {
  InvariantReport r;
  const QuadMesh &a = before.mesh, &b = after.mesh;
  auto fail = [&](std::string s) { r.failures.push_back(std::move(s)); };

  // 1. Valid.
  const ValidityReport v = check_validity(b, after.build_problems);
  if (!v.ok()) fail("not valid: " + v.first_line());

  // Index the output by tags.
  std::unordered_map<std::size_t, Node> node_b;
  for (std::size_t i = 0; i < b.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (!b.is_deleted(n)) node_b[b.tag(n)] = n;
  }
  std::unordered_map<std::size_t, Quad> quad_b;
  for (std::size_t i = 0; i < b.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!b.is_deleted(q)) quad_b[b.tag(q)] = q;
  }

  // 2. Local: input quads sharing no node with the region are unchanged.
  std::set<std::size_t> region_nodes;
  for (std::size_t i = 0; i < a.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (a.is_deleted(q) || !region.count(a.tag(q))) continue;
    for (int k = 0; k < 4; ++k) region_nodes.insert(a.tag(a.corner(q, k)));
  }
  std::size_t changed_outside = 0;
  for (std::size_t i = 0; i < a.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (a.is_deleted(q)) continue;
    bool near = false;
    for (int k = 0; k < 4; ++k) near |= region_nodes.count(a.tag(a.corner(q, k))) > 0;
    if (near) continue;
    auto it = quad_b.find(a.tag(q));
    bool same = it != quad_b.end();
    if (same) {
      const auto ca = a.file_corners(q), cb = b.file_corners(it->second);
      for (int k = 0; k < 4 && same; ++k) {
        same = a.tag(ca[static_cast<std::size_t>(k)]) == b.tag(cb[static_cast<std::size_t>(k)]) &&
               std::memcmp(a.position(ca[static_cast<std::size_t>(k)]).data(), b.position(cb[static_cast<std::size_t>(k)]).data(),
                           3 * sizeof(double)) == 0;
      }
    }
    if (!same && changed_outside++ < 5) fail(fmt::format("quad {} outside the region and its halo changed", a.tag(q)));
  }

  // 3. Geometry: model points stay, curve nodes stay on their curve, area, groups.
  const PolylineGeometry curves(a);
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < a.node_capacity(); ++i) box.extend(a.position(Node(static_cast<std::uint32_t>(i))));
  const double scale = std::max(box.diagonal().norm(), 1e-300);
  for (std::size_t i = 0; i < a.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (a.is_deleted(n) || a.classification(n).dim != GeomDim::point || a.is_isolated(n)) continue;
    auto it = node_b.find(a.tag(n));
    if (it == node_b.end()) {
      fail(fmt::format("model-point node {} vanished", a.tag(n)));
      continue;
    }
    if (std::memcmp(a.position(n).data(), b.position(it->second).data(), 3 * sizeof(double)) != 0)
      fail(fmt::format("model-point node {} moved", a.tag(n)));
  }
  // Periodic pairs keep their correspondence: both nodes stay, unmoved, and the section with them.
  if (before.header.periodic.size() != after.header.periodic.size()) fail("the $Periodic section changed");
  for (std::size_t k = 0; k < before.header.periodic.size() && k < after.header.periodic.size(); ++k)
    if (before.header.periodic[k].nodes != after.header.periodic[k].nodes)
      fail(fmt::format("the periodic pairs of entity {} changed", before.header.periodic[k].tag));
  std::map<std::size_t, Node> node_a;
  for (std::size_t i = 0; i < a.node_capacity(); ++i)
    if (!a.is_deleted(Node(static_cast<std::uint32_t>(i)))) node_a[a.tag(Node(static_cast<std::uint32_t>(i)))] = Node(static_cast<std::uint32_t>(i));
  std::size_t periodic_moved = 0;
  for (const MshPeriodic& p : before.header.periodic)
    for (std::size_t t : p.nodes) {
      auto ia = node_a.find(t);
      auto ib = node_b.find(t);
      if (ia == node_a.end()) continue;
      if ((ib == node_b.end() ||
           std::memcmp(a.position(ia->second).data(), b.position(ib->second).data(), 3 * sizeof(double)) != 0) &&
          periodic_moved++ < 5)
        fail(fmt::format("periodic node {} moved or vanished", t));
    }
  std::size_t off_curve = 0;
  for (std::size_t i = 0; i < b.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (b.is_deleted(n) || b.classification(n).dim != GeomDim::curve) continue;
    const CurvePoint cp = curves.project_to_curve(b.classification(n).entity, b.position(n));
    if ((cp.p - b.position(n)).norm() > (opt.curve_tolerance > 0 ? opt.curve_tolerance : 1e-9 * scale) && off_curve++ < 5)
      fail(fmt::format("curve node {} is {:.3g} off curve {}", b.tag(n), (cp.p - b.position(n)).norm(), b.classification(n).entity));
  }
  // Nodes of curved surfaces stay on the surface: on the input's facets within twice their chordal
  // error (a facet's middle lies farther from the smooth surface than its edges' sagitta).
  std::size_t off_surface = 0;
  bool curved = false;
  for (const auto& [surface, info] : a.surfaces()) curved = curved || info.shape != nullptr;
  for (std::size_t i = 0; i < b.node_capacity() && curved; ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (b.is_deleted(n) || b.classification(n).dim != GeomDim::surface) continue;
    const auto& shape = a.surface_info(b.classification(n).entity).shape;
    if (!shape) continue;
    const double d = (shape->closest(b.position(n)).p - b.position(n)).norm();
    if (d > 2 * shape->chordal_error() + 1e-9 * scale && off_surface++ < 5)
      fail(fmt::format("node {} is {:.3g} off surface {} (its facets' chordal error is {:.3g})", b.tag(n), d,
                       b.classification(n).entity, shape->chordal_error()));
  }
  // The area: exact where surfaces are planar and boundaries straight; on curved surfaces the
  // facets change with the nodes (up to the chordal error), here within 2 %.
  const double area_tolerance = curved ? std::max(opt.area_tolerance, 2e-2) : opt.area_tolerance;
  const double area_a = summarize_quality(a).area, area_b = summarize_quality(b).area;
  if (std::abs(area_b - area_a) > area_tolerance * std::abs(area_a))
    fail(fmt::format("area changed from {:.12g} to {:.12g}", area_a, area_b));
  if (before.header.physical_names.size() != after.header.physical_names.size()) fail("physical names changed");
  for (std::size_t i = 0; i < before.header.physical_names.size() && i < after.header.physical_names.size(); ++i) {
    const auto &p = before.header.physical_names[i], &q = after.header.physical_names[i];
    if (p.dim != q.dim || p.tag != q.tag || p.name != q.name) fail("physical group " + p.name + " changed");
  }
  std::map<std::pair<int, int>, std::vector<int>> ent_a, ent_b;
  for (const MshEntity& e : before.header.entities) ent_a[{e.dim, e.tag}] = e.physicals;
  for (const MshEntity& e : after.header.entities) ent_b[{e.dim, e.tag}] = e.physicals;
  for (auto& [k, phys] : ent_a) {
    auto it = ent_b.find(k);
    if (it == ent_b.end() || it->second != phys) fail(fmt::format("entity ({}, {}) or its physical groups changed", k.first, k.second));
  }

  // The paper's weak spot: no new interior node of valence 6 or more.
  if (opt.no_new_high_valence) {
    std::unordered_map<std::size_t, int> val_a;
    for (std::size_t i = 0; i < a.node_capacity(); ++i) {
      const Node n(static_cast<std::uint32_t>(i));
      if (!a.is_deleted(n) && !a.is_isolated(n)) val_a[a.tag(n)] = a.valence(n);
    }
    for (std::size_t i = 0; i < b.node_capacity(); ++i) {
      const Node n(static_cast<std::uint32_t>(i));
      if (b.is_deleted(n) || b.is_isolated(n) || b.is_boundary(n)) continue;
      const int val = b.valence(n);
      if (val < 6) continue;
      auto it = val_a.find(b.tag(n));
      if (it == val_a.end() || it->second < val) fail(fmt::format("interior node {} has valence {}", b.tag(n), val));
    }
  }
  return r;
}

}  // namespace quadlasso::test
