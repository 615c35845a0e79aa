// What a solver's preprocessing step does with quadlasso: it has a mesh in memory, builds a
// QuadMesh from it, marks where the mesh may be coarser, coarsens, and reads the result back,
// all through the installed headers and library, with no file in between.
//
// The mesh: a 40 x 20 grid of unit squares, classified like a Gmsh rectangle (corners on model
// points, sides on curves with line elements). The region: its right half. The program checks
// that the result is valid, has fewer quads, kept the left half exactly, and kept the boundary
// line elements matching the boundary. Exit code 0 when all holds.

#include <array>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include <quadlasso/coarsen/coarsen.h>
#include <quadlasso/coarsen/region.h>
#include <quadlasso/core/quad_mesh.h>
#include <quadlasso/core/quality.h>
#include <quadlasso/core/validity.h>
#include <quadlasso/history/journal.h>

using namespace quadlasso;

namespace {

constexpr int nx = 40, ny = 20;

QuadMesh grid() {
  QuadMesh m;
  std::vector<Node> nodes;
  std::size_t tag = 1;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      NodeClass c;
      const bool bottom = j == 0, top = j == ny, left = i == 0, right = i == nx;
      if ((bottom || top) && (left || right)) {
        c.dim = GeomDim::point;
        c.entity = bottom ? (left ? 1 : 2) : (right ? 3 : 4);
      } else if (bottom || top || left || right) {
        c.dim = GeomDim::curve;
        c.entity = bottom ? 1 : right ? 2 : top ? 3 : 4;
      } else {
        c.dim = GeomDim::surface;
        c.entity = 1;
      }
      nodes.push_back(m.add_node(Vec3(i, j, 0), tag++, c));
    }
  auto node = [&](int i, int j) { return nodes[static_cast<std::size_t>(j * (nx + 1) + i)]; };
  for (int p = 1; p <= 4; ++p) m.add_model_point(p);
  m.set_curve_points(1, {1, 2});
  m.set_curve_points(2, {2, 3});
  m.set_curve_points(3, {3, 4});
  m.set_curve_points(4, {4, 1});
  std::size_t etag = 1;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) m.add_quad({node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)}, 1, etag++);
  for (int i = 0; i < nx; ++i) m.add_line(node(i, 0), node(i + 1, 0), 1, etag++);
  for (int j = 0; j < ny; ++j) m.add_line(node(nx, j), node(nx, j + 1), 2, etag++);
  for (int i = nx; i > 0; --i) m.add_line(node(i, ny), node(i - 1, ny), 3, etag++);
  for (int j = ny; j > 0; --j) m.add_line(node(0, j), node(0, j - 1), 4, etag++);
  for (const BuildProblem& p : m.finalize()) std::printf("build problem: %s\n", p.message.c_str());
  return m;
}

// Every live quad as (tag -> its corner positions): what "unchanged" means.
std::map<std::size_t, std::array<Vec3, 4>> quads_left_of(const QuadMesh& m, double x) {
  std::map<std::size_t, std::array<Vec3, 4>> out;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q) && m.centroid(q).x() < x) out[m.tag(q)] = m.points(q);
  }
  return out;
}

int fail(const char* what) {
  std::printf("FAILED: %s\n", what);
  return 1;
}

}  // namespace

int main() {
  QuadMesh mesh = grid();
  if (!check_validity(mesh).ok()) return fail("the grid built in memory is not valid");
  const std::size_t before = mesh.n_quads();

  // The right half may change; the left half (and a band of one quad next to it, which the
  // smoothing may touch) must not.
  const Region region = parse_region("box:20,0,40,20", mesh);
  const auto kept_before = quads_left_of(mesh, 19);

  CoarsenOptions options;
  options.ratio = 0.5;
  Journal journal(mesh);
  const CoarsenReport report = coarsen(journal, region, options);

  const ValidityReport valid = check_validity(mesh);
  if (!valid.ok()) return fail(valid.first_line().c_str());
  const QualitySummary q = summarize_quality(mesh);
  std::printf("quads %zu -> %zu (region %zu -> %zu, goal %zu), %zu passes, scaled Jacobian min %.3f, area %.6g\n", before,
              mesh.n_quads(), report.region_before, report.region_after, report.goal, report.passes.size(),
              q.min_scaled_jacobian, q.area);
  if (mesh.n_quads() >= before) return fail("no quad was removed");
  if (mesh.n_quads() != report.quads_after) return fail("the report and the mesh disagree");
  if (q.inverted != 0) return fail("inverted quads");
  if (q.area < 800 - 1e-9 || q.area > 800 + 1e-9) return fail("the area changed");
  if (quads_left_of(mesh, 19) != kept_before) return fail("a quad outside the region changed");

  // The journal undoes it all, exactly: a preprocessing step can go back to the solver's mesh.
  journal.undo_to(0);
  if (mesh.n_quads() != before) return fail("undo did not give back the mesh");
  std::printf("undone: %zu quads\n", mesh.n_quads());
  return 0;
}
