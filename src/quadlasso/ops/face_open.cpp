#include "quadlasso/ops/face_open.h"

#include <algorithm>

namespace quadlasso {

namespace {

// The outgoing half-edges of v counter-clockwise, and the positions of ha and hb in that list.
bool split_sides(const QuadMesh& m, HalfEdge ha, HalfEdge hb, std::vector<HalfEdge>& out, std::size_t& ia, std::size_t& ib) {
  const Node v = m.from(ha);
  m.outgoing(v, out);
  auto a = std::find(out.begin(), out.end(), ha), b = std::find(out.begin(), out.end(), hb);
  if (a == out.end() || b == out.end()) return false;
  ia = static_cast<std::size_t>(a - out.begin());
  ib = static_cast<std::size_t>(b - out.begin());
  return true;
}

}  // namespace

bool is_face_open_ok(const QuadMesh& m, HalfEdge ha, HalfEdge hb, std::string* why) {
  auto fail = [&](const char* s) {
    if (why) *why = s;
    return false;
  };
  if (!ha.is_valid() || !hb.is_valid() || ha.idx() >= 4 * m.quad_capacity() || hb.idx() >= 4 * m.quad_capacity())
    return fail("no such edges");
  const Node v = m.from(ha);
  if (m.from(hb) != v) return fail("the two edges do not start at the same node");
  if (m.is_boundary(v)) return fail("the node is on the boundary");
  if (m.classification(v).dim != GeomDim::surface) return fail("the node lies on a curve or model point");
  std::vector<HalfEdge> out;
  std::size_t ia = 0, ib = 0;
  if (!split_sides(m, ha, hb, out, ia, ib)) return fail("the edges are not edges of the node");
  const std::size_t n = out.size();
  const std::size_t side1 = (ib + n - ia) % n;  // quads from ha up to hb
  if (side1 < 2 || n - side1 < 2) return fail("the two edges belong to one quad");
  if (why) why->clear();
  return true;
}

Quad open_face(Journal& j, HalfEdge ha, HalfEdge hb, const CommitCheck& check) {
  const QuadMesh& m = j.mesh();
  if (!is_face_open_ok(m, ha, hb)) return {};
  std::vector<HalfEdge> out;
  std::size_t ia = 0, ib = 0;
  split_sides(m, ha, hb, out, ia, ib);
  const std::size_t n = out.size();
  const Node v = m.from(ha), a = m.to(ha), b = m.to(hb);
  std::vector<Quad> side1, side2;
  for (std::size_t k = ia; k != ib; k = (k + 1) % n) side1.push_back(quad_of(out[k]));
  for (std::size_t k = ib; k != ia; k = (k + 1) % n) side2.push_back(quad_of(out[k]));
  auto centre = [&](const std::vector<Quad>& qs) {
    Vec3 c = Vec3::Zero();
    for (Quad q : qs) c += m.centroid(q);
    return Vec3(c / static_cast<double>(qs.size()));
  };
  const Vec3 p = m.position(v), c1 = centre(side1), c2 = centre(side2);
  const int surface = m.surface(quad_of(ha));
  for (double t : {1.0 / 3.0, 1.0 / 6.0, 1.0 / 12.0}) {
    Transaction tx(j);
    const Node w = j.add_node(p + t * (c1 - p), m.classification(v));
    for (Quad q : side1) {
      auto c = m.corners(q);
      for (Node& x : c)
        if (x == v) x = w;
      j.set_corners(q, c);
    }
    j.move_node(v, p + t * (c2 - p));
    const Quad fresh = j.add_quad({v, a, w, b}, surface);
    if (tx.commit(check)) return fresh;
  }
  return {};
}

}  // namespace quadlasso
