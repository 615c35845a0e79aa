#include "quadlasso/ops/corner_template.h"

#include <algorithm>

namespace quadlasso {

namespace {

struct Site {
  Node i, x, o, y, a_i, a_o, b_i, b_o;
};

bool site_nodes(const QuadMesh& m, Quad c, int k, Site& s, Quad& a, Quad& b) {
  const HalfEdge h0 = half_edge(c, k);             // i -> x
  const HalfEdge h3 = half_edge(c, (k + 3) % 4);   // y -> i
  const HalfEdge ta = m.twin(h0), tb = m.twin(h3);  // x -> i in A, i -> y in B
  if (!ta.is_valid() || !tb.is_valid()) return false;
  a = quad_of(ta);
  b = quad_of(tb);
  s.i = m.from(h0);
  s.x = m.to(h0);
  s.o = m.to(next(h0));
  s.y = m.from(h3);
  s.a_i = m.to(next(ta));
  s.a_o = m.to(next(next(ta)));
  s.b_o = m.to(next(tb));
  s.b_i = m.to(next(next(tb)));
  return true;
}

}  // namespace

bool corner_template_site(const QuadMesh& m, Quad c, int k, CornerTemplate& t) {
  if (c.idx() >= m.quad_capacity() || m.is_deleted(c) || k < 0 || k > 3) return false;
  Site s;
  Quad a, b;
  if (!site_nodes(m, c, k, s, a, b)) return false;
  t = CornerTemplate{};
  t.a = a;
  t.b = b;
  t.c = c;
  t.i = s.i;
  return true;
}

bool is_corner_template_ok(const QuadMesh& m, Quad c, int k, std::string* why) {
  auto fail = [&](const char* s) {
    if (why) *why = s;
    return false;
  };
  CornerTemplate t;
  if (!corner_template_site(m, c, k, t)) return fail("the corner quad has no neighbour across an edge at the corner");
  Site s;
  Quad a, b;
  site_nodes(m, c, k, s, a, b);
  if (a == b || a == c || b == c) return fail("the three quads are not distinct");
  if (m.surface(a) != m.surface(c) || m.surface(b) != m.surface(c)) return fail("the quads lie on different surfaces");
  std::array<Node, 8> all{s.i, s.x, s.o, s.y, s.a_i, s.a_o, s.b_i, s.b_o};
  std::sort(all.begin(), all.end());
  if (std::adjacent_find(all.begin(), all.end()) != all.end()) return fail("the three quads do not form a corner");
  if (m.is_boundary(s.i) || m.valence(s.i) < 4) return fail("the corner node must be interior with four quads or more");
  for (Node w : {s.x, s.y})
    if (!m.is_boundary(w) && m.valence(w) < 4) return fail("a side node would be left with two quads");
  for (Node w : {s.x, s.y})
    if (m.classification(w).dim != GeomDim::surface) return fail("a side node lies on a curve and cannot move");
  if (why) why->clear();
  return true;
}

bool insert_corner_template(Journal& j, Quad c, int k, CornerTemplate& t, const CommitCheck& check) {
  const QuadMesh& m = j.mesh();
  if (!is_corner_template_ok(m, c, k)) return false;
  Site s;
  Quad a, b;
  site_nodes(m, c, k, s, a, b);
  corner_template_site(m, c, k, t);
  const Vec3 centre = m.centroid(c);
  const Vec3 px = m.position(s.x), py = m.position(s.y);
  NodeClass cls;
  cls.dim = GeomDim::surface;
  cls.entity = m.surface(c);
  const int surface = m.surface(c);
  for (double shift : {0.25, 0.125, 0.0}) {
    Transaction tx(j);
    const Node r = j.add_node(centre, cls);
    j.set_corners(a, {s.a_o, r, s.i, s.a_i});
    j.set_corners(b, {r, s.b_o, s.b_i, s.i});
    j.set_corners(c, {s.a_o, s.x, s.o, r});
    const Quad o2 = j.add_quad({s.o, s.y, s.b_o, r}, surface);
    if (shift > 0) {
      // x and y lie on straight lines a_o-x-o and o-y-b_o: pushed away from r they stop being
      // 180-degree corners of O1 and O2.
      j.move_node(s.x, px + shift * (px - centre));
      j.move_node(s.y, py + shift * (py - centre));
    }
    if (tx.commit(check)) {
      t.p1 = a;
      t.p2 = b;
      t.o1 = c;
      t.o2 = o2;
      t.r = r;
      return true;
    }
  }
  return false;
}

}  // namespace quadlasso
