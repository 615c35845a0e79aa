#pragma once
//! \file quad_mesh.h
//! QuadMesh: a quad-only corner table with half-edge navigation.
//!
//! Quad `q` owns half-edges `4q+0..4q+3`; half-edge `4q+i` runs from corner `i` to corner
//! `(i+1)%4`. `twin(h)` is the half-edge of the neighbouring quad across the same edge, or
//! invalid on a boundary. Quads are stored counter-clockwise about their surface normal: at
//! `finalize()` each surface whose quads run the other way in the file is flipped in memory and
//! flipped back when written, so a file round trip reproduces the corner order exactly.
//!
//! Deletion is lazy (flags), because coarsening deletes far more than it adds; `compact()`
//! removes deleted entries. Every node carries its Gmsh tag and geometric classification (model
//! point, curve or surface; entity tag; curve parameter when known); every quad its Gmsh tag and
//! surface entity; line elements (boundary and interface edges written as Gmsh lines) their tag
//! and curve entity.
//!
//! Edits go through the `raw_*` mutators, which do not maintain twins, followed by `relink()`
//! over the affected quads. Code outside the history layer should not call them directly: the
//! journal (`history/journal.h`) wraps them so that every edit can be undone exactly.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "quadlasso/core/handles.h"
#include "quadlasso/core/scratch.h"
#include "quadlasso/core/surface_shape.h"
#include "quadlasso/core/vec3.h"

namespace quadlasso {

//! Dimension of the model entity a node is classified on.
enum class GeomDim : std::int8_t { point = 0, curve = 1, surface = 2 };

//! Where a node lies in the model: on a model point, on a curve (with parameter, if known), or
//! inside a surface.
struct NodeClass {
  GeomDim dim = GeomDim::surface;
  int entity = 0;                                        //!< Gmsh entity tag
  double u = std::numeric_limits<double>::quiet_NaN();  //!< curve parameter, NaN if unknown

  bool operator==(const NodeClass& o) const {
    return dim == o.dim && entity == o.entity && (u == o.u || (std::isnan(u) && std::isnan(o.u)));
  }
  bool operator!=(const NodeClass& o) const { return !(*this == o); }
};

//! Per-surface facts the mesh needs: its unit normal (planar surfaces), whether its quads are
//! stored reversed with respect to the file, and for a curved surface its shape (the facets of the
//! mesh it was finalized with: what its corners are signed against and what moved nodes stay on).
struct SurfaceInfo {
  Vec3 normal = Vec3::UnitZ();
  bool flipped = false;
  bool planar = true;
  double planarity_error = 0.0;  //!< largest node distance from the fitted plane
  std::shared_ptr<const SurfaceShape> shape;  //!< curved surfaces only (null when planar)
};

//! A topology problem found while building the connectivity (finalize).
struct BuildProblem {
  enum class Kind { degenerate_quad, nonmanifold_edge, orientation, surface_orientation_conflict };
  Kind kind;
  std::vector<std::size_t> quad_tags;  //!< Gmsh tags of the quads involved
  std::string message;
};

struct SubMesh;

class QuadMesh {
 public:
  QuadMesh() = default;

  // ------------------------------------------------------------------ building
  //! Appends a node. `tag` is its Gmsh node tag (must be unique).
  Node add_node(const Vec3& p, std::size_t tag, NodeClass c = {});
  //! Appends a quad with corners in file order on surface entity `surface`.
  Quad add_quad(const std::array<Node, 4>& corners, int surface, std::size_t tag);
  //! Appends a line element on curve entity `curve`.
  Line add_line(Node a, Node b, int curve, std::size_t tag);
  //! Declares the model points bounding a curve (needed to decide which merges are legal).
  void set_curve_points(int curve, std::vector<int> points);
  //! Declares a model point (entity of dimension 0).
  void add_model_point(int point);
  //! Marks a node as fixed: it never moves, merges away or vanishes, like a model point (the
  //! nodes of a periodic correspondence, which must keep their counterpart). Nodes added later
  //! are not fixed.
  void set_fixed(Node v, bool fixed = true);

  //! Orients every surface consistently, links twins, computes surface normals and the
  //! per-node outgoing half-edges. Problems are returned, not thrown: `check` reports them.
  std::vector<BuildProblem> finalize();
  bool finalized() const { return finalized_; }

  // ------------------------------------------------------------------ sizes
  //! Array sizes, deleted entries included: valid indices are 0..n-1.
  std::size_t node_capacity() const { return pos_.size(); }
  std::size_t quad_capacity() const { return quad_tag_.size(); }
  std::size_t line_capacity() const { return line_tag_.size(); }
  //! Live (not deleted) counts.
  std::size_t n_nodes() const { return n_live_nodes_; }
  std::size_t n_quads() const { return n_live_quads_; }
  std::size_t n_lines() const { return n_live_lines_; }

  // ------------------------------------------------------------------ nodes
  const Vec3& position(Node v) const { return pos_[v.idx()]; }
  std::size_t tag(Node v) const { return node_tag_[v.idx()]; }
  const NodeClass& classification(Node v) const { return node_class_[v.idx()]; }
  bool is_deleted(Node v) const { return node_deleted_[v.idx()] != 0; }
  bool is_fixed(Node v) const { return v.idx() < node_fixed_.size() && node_fixed_[v.idx()] != 0; }
  bool has_fixed_nodes() const { return !node_fixed_.empty(); }
  //! The canonical outgoing half-edge: the boundary one if the node is on a boundary,
  //! otherwise the lowest-indexed one. Invalid for a node without quads.
  HalfEdge out_half_edge(Node v) const { return node_he_[v.idx()]; }
  bool is_boundary(Node v) const;
  bool is_isolated(Node v) const { return !node_he_[v.idx()].is_valid(); }
  //! Number of quads around the node.
  int valence(Node v) const;
  //! Outgoing half-edges around a node, counter-clockwise, starting at out_half_edge(v).
  //! Valid on a valid (manifold) mesh.
  void outgoing(Node v, std::vector<HalfEdge>& out) const;
  //! Quads around a node, counter-clockwise.
  void quads_around(Node v, std::vector<Quad>& out) const;
  //! Neighbouring nodes (along edges), counter-clockwise; on a boundary both ends are included.
  void neighbours(Node v, std::vector<Node>& out) const;

  // ------------------------------------------------------------------ quads
  std::size_t tag(Quad q) const { return quad_tag_[q.idx()]; }
  int surface(Quad q) const { return quad_surface_[q.idx()]; }
  bool is_deleted(Quad q) const { return quad_deleted_[q.idx()] != 0; }
  Node corner(Quad q, int i) const { return corner_[q.idx() * 4 + static_cast<unsigned>(i)]; }
  std::array<Node, 4> corners(Quad q) const;
  //! Corner nodes in the order the file has them (undoing the surface flip).
  std::array<Node, 4> file_corners(Quad q) const;
  //! Corner positions in stored (counter-clockwise) order.
  std::array<Vec3, 4> points(Quad q) const;
  //! The unit normal of the surface the quad lies on: the plane's normal, or on a curved surface
  //! the surface's normal at the quad's centroid.
  Vec3 normal(Quad q) const;
  //! The unit normal of `surface` at p: the plane's normal, or on a curved surface its shape's
  //! normal at the point of the shape closest to p. Corners are signed against it.
  Vec3 normal_at(int surface, const Vec3& p) const;
  //! Signed area against the surface normal (negative when inverted).
  double area(Quad q) const;
  Vec3 centroid(Quad q) const;

  // ------------------------------------------------------------------ half-edges
  Node from(HalfEdge h) const { return corner_[h.idx()]; }
  Node to(HalfEdge h) const { return corner_[next(h).idx()]; }
  HalfEdge twin(HalfEdge h) const { return twin_[h.idx()]; }
  bool is_boundary(HalfEdge h) const { return !twin_[h.idx()].is_valid(); }
  //! Next outgoing half-edge counter-clockwise around from(h); invalid at a boundary.
  HalfEdge ccw_rotated(HalfEdge h) const { return twin(prev(h)); }
  //! Next outgoing half-edge clockwise around from(h); invalid at a boundary.
  HalfEdge cw_rotated(HalfEdge h) const {
    HalfEdge t = twin(h);
    return t.is_valid() ? next(t) : HalfEdge();
  }
  //! The half-edge of quad q running from a to b, or invalid.
  HalfEdge find_half_edge(Quad q, Node a, Node b) const;
  //! The half-edge from a to b anywhere in the mesh (searches around a), or invalid.
  HalfEdge find_half_edge(Node a, Node b) const;

  // ------------------------------------------------------------------ lines
  std::size_t tag(Line l) const { return line_tag_[l.idx()]; }
  int curve(Line l) const { return line_curve_[l.idx()]; }
  bool is_deleted(Line l) const { return line_deleted_[l.idx()] != 0; }
  std::array<Node, 2> line_nodes(Line l) const { return line_nodes_[l.idx()]; }

  // ------------------------------------------------------------------ model
  const std::map<int, SurfaceInfo>& surfaces() const { return surfaces_; }
  const SurfaceInfo& surface_info(int surface) const;
  const std::map<int, std::vector<int>>& curve_points() const { return curve_points_; }
  //! True when model point `point` bounds curve `curve`.
  bool curve_has_point(int curve, int point) const;
  bool is_model_point(int point) const;
  std::size_t max_node_tag() const { return max_node_tag_; }
  std::size_t max_element_tag() const { return max_element_tag_; }

  // ------------------------------------------------------------------ low-level edits
  // These keep no twins up to date: call relink() over every quad whose connectivity may have
  // changed (see its contract). Use them through the journal (history/journal.h).
  Node raw_add_node(const Vec3& p, std::size_t tag, NodeClass c);
  void raw_pop_node();
  void raw_set_node_deleted(Node v, bool deleted);
  void raw_set_position(Node v, const Vec3& p) { pos_[v.idx()] = p; }
  void raw_set_class(Node v, const NodeClass& c) { node_class_[v.idx()] = c; }
  //! Appends a quad whose corners are already in stored (counter-clockwise) order.
  Quad raw_add_quad(const std::array<Node, 4>& corners, int surface, std::size_t tag);
  void raw_pop_quad();
  void raw_set_quad_deleted(Quad q, bool deleted);
  void raw_set_corners(Quad q, const std::array<Node, 4>& corners);
  Line raw_add_line(Node a, Node b, int curve, std::size_t tag);
  void raw_pop_line();
  void raw_set_line_deleted(Line l, bool deleted);
  void raw_set_line_nodes(Line l, Node a, Node b) { line_nodes_[l.idx()] = {a, b}; }
  //! Sets the tag high-water marks new tags are allocated above (restored by undo).
  void raw_set_high_water(std::size_t node_tag, std::size_t element_tag);
  //! Re-links twins among `quads` and recomputes the outgoing half-edge of their nodes and of
  //! `extra_nodes`. Contract: `quads` holds every live or deleted quad whose corners changed and
  //! every quad incident (before or after the edit) to a node whose incidence changed. Returns
  //! false when a directed edge occurs twice (non-manifold or misoriented result).
  bool relink(const std::vector<Quad>& quads, const std::vector<Node>& extra_nodes = {});

  //! Removes deleted entries, keeping the relative order of the live ones. Invalidates handles.
  void compact();

  //! A copy of part of the mesh (see SubMesh): `quads` (live, sorted, each once), their nodes, and
  //! `lines` (live, sorted) whose two nodes are among them. Everything else of the model (surfaces,
  //! curve end points, model points, tag high-water marks) is copied whole.
  void extract(const std::vector<Quad>& quads, const std::vector<Line>& lines, SubMesh& out) const;

  //! Recomputes the normal of every surface from its quads (area-weighted).
  void update_surface_normals();
  //! Replaces the shape of a curved surface (e.g. by one with the CAD model's normals); copies of
  //! the mesh share it.
  void set_surface_shape(int surface, std::shared_ptr<const SurfaceShape> shape);

 private:
  void link_all_twins(std::vector<BuildProblem>& problems);
  void orient_surfaces(std::vector<BuildProblem>& problems);
  void compute_canonical_out(Node v, HalfEdge any_out);
  void compute_all_canonical_out();

  // nodes
  std::vector<Vec3> pos_;
  std::vector<std::size_t> node_tag_;
  std::vector<NodeClass> node_class_;
  std::vector<HalfEdge> node_he_;
  std::vector<std::uint8_t> node_deleted_;
  std::vector<std::uint8_t> node_fixed_;  // empty when no node is fixed; may be shorter than the nodes
  // quads
  std::vector<Node> corner_;
  std::vector<HalfEdge> twin_;
  std::vector<std::size_t> quad_tag_;
  std::vector<int> quad_surface_;
  std::vector<std::uint8_t> quad_deleted_;
  // lines
  std::vector<std::array<Node, 2>> line_nodes_;
  std::vector<std::size_t> line_tag_;
  std::vector<int> line_curve_;
  std::vector<std::uint8_t> line_deleted_;
  // model
  std::map<int, SurfaceInfo> surfaces_;
  std::map<int, std::vector<int>> curve_points_;
  std::vector<int> model_points_;  // sorted

  // Working memory of relink() (not copied with the mesh).
  struct RelinkScratch {
    StampSet in_set;
    EdgeTable local;
    StampMap<HalfEdge> any_out;
    std::vector<Quad> members, live;
    std::vector<std::uint32_t> nodes;
  };
  Scratch<RelinkScratch> relink_scratch_;

  std::size_t n_live_nodes_ = 0, n_live_quads_ = 0, n_live_lines_ = 0;
  std::size_t max_node_tag_ = 0, max_element_tag_ = 0;
  bool finalized_ = false;
};

//! Part of a mesh, copied so that it can be edited on its own (a patch around some lassos, worked
//! on by one thread while others work on other patches). Local entries follow the source's order;
//! the vectors map local indices to source ones. Edges shared with quads outside the copy are
//! boundary edges in it: a node with quads outside (`frozen`) must not be moved, merged or have
//! its quads changed, since the copy does not see all of them.
struct SubMesh {
  QuadMesh mesh;
  std::vector<Node> node;              //!< local node index -> source node
  std::vector<Quad> quad;              //!< local quad index -> source quad
  std::vector<Line> line;              //!< local line index -> source line
  std::vector<std::uint8_t> frozen;    //!< per local node: it has quads outside the copy
};

}  // namespace quadlasso
