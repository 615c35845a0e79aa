#include "quadlasso/ops/doublet.h"

#include <fmt/format.h>

namespace quadlasso {

bool is_doublet_insertion_ok(const QuadMesh& m, Quad q, int k, std::string* why) {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (q.idx() >= m.quad_capacity() || m.is_deleted(q)) return fail("no such quad");
  if (k < 0 || k > 3) return fail("the diagonal must start at corner 0..3");
  if (why) why->clear();
  return true;
}

Node insert_doublet(Journal& j, Quad q, int k) {
  if (!is_doublet_insertion_ok(j.mesh(), q, k)) return {};
  const QuadMesh& m = j.mesh();
  auto c = m.corners(q);
  const Node ck = c[static_cast<std::size_t>(k)], c1 = c[static_cast<std::size_t>((k + 1) % 4)];
  const Node c2 = c[static_cast<std::size_t>((k + 2) % 4)], c3 = c[static_cast<std::size_t>((k + 3) % 4)];
  NodeClass cls;
  cls.dim = GeomDim::surface;
  cls.entity = m.surface(q);
  Transaction tx(j);
  const Node e = j.add_node(m.centroid(q), cls);
  const int surface = m.surface(q);
  j.set_corners(q, {ck, c1, c2, e});
  j.add_quad({ck, e, c2, c3}, surface);
  CommitCheck check;
  check.allow_doublets = true;
  check.require_positive = false;
  return tx.commit(check) ? e : Node();
}

bool is_doublet(const QuadMesh& m, Node e) {
  if (e.idx() >= m.node_capacity() || m.is_deleted(e) || m.is_boundary(e)) return false;
  std::vector<HalfEdge> out;
  m.outgoing(e, out);
  return out.size() == 2 && m.to(out[0]) != m.to(out[1]);
}

bool is_doublet_removal_ok(const QuadMesh& m, Node e, std::string* why) {
  if (!is_doublet(m, e)) {
    if (why) *why = "not an interior node of valence 2";
    return false;
  }
  // A node on an embedded curve or an embedded model point stays (and so do its quads).
  if (m.classification(e).dim != GeomDim::surface) {
    if (why) *why = "it lies on an embedded curve or model point";
    return false;
  }
  std::vector<Quad> fan;
  m.quads_around(e, fan);
  if (m.surface(fan[0]) != m.surface(fan[1])) {
    if (why) *why = "its two quads lie on different surfaces";
    return false;
  }
  if (why) why->clear();
  return true;
}

bool remove_doublet(Journal& j, Node e, const CommitCheck& check) {
  const QuadMesh& m = j.mesh();
  if (!is_doublet_removal_ok(m, e)) return false;
  std::vector<HalfEdge> out;
  m.outgoing(e, out);
  // Quad of out[i]: (e, a, x, b) going round; the union is (a, x, b, y) from the two quads.
  Quad qa = quad_of(out[0]), qb = quad_of(out[1]);
  if (m.tag(qb) < m.tag(qa)) std::swap(qa, qb);
  auto ring = [&](Quad q) {  // the three nodes of q after e, counter-clockwise
    std::array<Node, 3> r{};
    for (int i = 0; i < 4; ++i)
      if (m.corner(q, i) == e)
        for (int s = 1; s <= 3; ++s) r[static_cast<std::size_t>(s - 1)] = m.corner(q, (i + s) % 4);
    return r;
  };
  // qa = (e, ra0, ra1, ra2) and qb = (e, rb0, rb1, rb2) share both edges at e: ra0 == rb2 and
  // ra2 == rb0, so their union is (ra0, ra1, ra2, rb1).
  const auto ra = ring(qa), rb = ring(qb);
  Transaction tx(j);
  j.delete_quad(qb);
  j.set_corners(qa, {ra[0], ra[1], ra[2], rb[1]});
  j.delete_node(e);
  return tx.commit(check);
}

bool remove_doublets(Journal& j, const std::vector<Node>& nodes, const CommitCheck& check, std::vector<Node>* seen) {
  const QuadMesh& m = j.mesh();
  CommitCheck chain = check;
  chain.allow_doublets = true;
  std::vector<Node> work(nodes.rbegin(), nodes.rend()), nb;
  while (!work.empty()) {
    const Node v = work.back();
    work.pop_back();
    if (m.is_deleted(v) || !is_doublet(m, v)) continue;
    m.neighbours(v, nb);  // the two nodes both its quads share, and the two opposite corners
    if (!remove_doublet(j, v, chain)) return false;
    for (auto it = nb.rbegin(); it != nb.rend(); ++it) work.push_back(*it);
    if (seen != nullptr) seen->insert(seen->end(), nb.begin(), nb.end());
  }
  return true;
}

}  // namespace quadlasso
