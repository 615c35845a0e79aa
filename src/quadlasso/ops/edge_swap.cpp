#include "quadlasso/ops/edge_swap.h"

#include <algorithm>

namespace quadlasso {

bool edge_swap_result(const QuadMesh& m, HalfEdge h, Spin spin, std::array<Node, 4>& q1, std::array<Node, 4>& q2) {
  const HalfEdge t = m.twin(h);
  if (!t.is_valid()) return false;
  const Node u = m.from(h), v = m.to(h);
  const Node p = m.to(next(h)), q = m.to(next(next(h)));
  const Node r = m.to(next(t)), s = m.to(next(next(t)));
  if (spin == Spin::counter_clockwise) {
    q1 = {p, q, u, r};
    q2 = {r, s, v, p};
  } else {
    q1 = {s, v, p, q};
    q2 = {q, u, r, s};
  }
  return true;
}

bool is_edge_swap_ok(const QuadMesh& m, HalfEdge h, Spin spin, std::string* why) {
  auto fail = [&](const char* s) {
    if (why) *why = s;
    return false;
  };
  if (!h.is_valid() || h.idx() >= 4 * m.quad_capacity() || m.is_deleted(quad_of(h))) return fail("no such edge");
  const HalfEdge t = m.twin(h);
  if (!t.is_valid()) return fail("the edge is on the boundary");
  const Quad q1 = quad_of(h), q2 = quad_of(t);
  if (q1 == q2) return fail("the edge joins a quad to itself");
  if (m.surface(q1) != m.surface(q2)) return fail("the edge lies on a curve between two surfaces");
  const Node u = m.from(h), v = m.to(h);
  const NodeClass &cu = m.classification(u), &cv = m.classification(v);
  auto on_curve = [&](const NodeClass& a, const NodeClass& b) {
    if (a.dim == GeomDim::curve && b.dim == GeomDim::curve) return a.entity == b.entity;
    if (a.dim == GeomDim::curve && b.dim == GeomDim::point) return m.curve_has_point(a.entity, b.entity);
    if (b.dim == GeomDim::curve && a.dim == GeomDim::point) return m.curve_has_point(b.entity, a.entity);
    return false;
  };
  if (!m.is_boundary(u) && !m.is_boundary(v) && on_curve(cu, cv)) return fail("the edge lies on an embedded curve");
  const Node p = m.to(next(h)), q = m.to(next(next(h))), r = m.to(next(t)), s = m.to(next(next(t)));
  std::array<Node, 6> hex{u, v, p, q, r, s};
  std::sort(hex.begin(), hex.end());
  if (std::adjacent_find(hex.begin(), hex.end()) != hex.end()) return fail("the two quads share more than one edge");
  for (Node w : {u, v})
    if (!m.is_boundary(w) && m.valence(w) < 4) return fail("a node of the edge would be left with two quads");
  // The new edge must not exist already.
  const Node a = spin == Spin::counter_clockwise ? r : q;
  const Node b = spin == Spin::counter_clockwise ? p : s;
  if (m.find_half_edge(a, b).is_valid() || m.find_half_edge(b, a).is_valid()) return fail("the new edge exists already");
  if (why) why->clear();
  return true;
}

bool swap_edge(Journal& j, HalfEdge h, Spin spin, const CommitCheck& check) {
  const QuadMesh& m = j.mesh();
  if (!is_edge_swap_ok(m, h, spin)) return false;
  std::array<Node, 4> n1, n2;
  edge_swap_result(m, h, spin, n1, n2);
  const Quad q1 = quad_of(h), q2 = quad_of(m.twin(h));
  Transaction tx(j);
  j.set_corners(q1, n1);
  j.set_corners(q2, n2);
  return tx.commit(check);
}

}  // namespace quadlasso
