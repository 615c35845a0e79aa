#include "quadlasso/ops/face_close.h"

#include "quadlasso/ops/collapse.h"

namespace quadlasso {

bool is_face_close_ok(const QuadMesh& m, Quad q, int k, const Geometry* geometry, std::string* why) {
  if (q.idx() >= m.quad_capacity() || m.is_deleted(q) || k < 0 || k > 3) {
    if (why) *why = "no such quad or corner";
    return false;
  }
  return is_collapse_ok(m, {q}, {{m.corner(q, k), m.corner(q, (k + 2) % 4)}}, geometry, why);
}

bool close_face(Journal& j, Quad q, int k, const Geometry* geometry, const CommitCheck& check) {
  const QuadMesh& m = j.mesh();
  if (!is_face_close_ok(m, q, k, geometry)) return false;
  return collapse(j, {q}, {{m.corner(q, k), m.corner(q, (k + 2) % 4)}}, geometry, check);
}

}  // namespace quadlasso
