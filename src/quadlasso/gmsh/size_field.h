#pragma once
//! \file size_field.h
//! The wanted element size of `quadlasso coarsen --size-field SPEC`, evaluated by Gmsh itself.
//!
//! SPEC is one of:
//! - a path ending in `.geo`: a Gmsh script whose `Background Field` is the wanted size. It may
//!   `Merge` or `Include` the model, so that Distance and Threshold fields can refer to the model's
//!   curves. A script that defines no geometry of its own (fields only) is read into the `--geo`
//!   model when there is one, so its fields can refer to that model's curves directly.
//! - a path ending in `.pos` or `.msh`: a post-processing view holding the wanted size (scalar,
//!   per node or per element). The file's first view is used, at its last time step.
//! - anything else: a Gmsh MathEval expression in x, y, z, such as `0.12+0.24*Abs(x-8)`.
//!
//! Evaluation is batched: fields (expressions and .geo files) through Gmsh's
//! `Plugin(MeshSizeFieldView)` on a list view of all the points at once (after `generate(1)` for
//! .geo files, without which Distance fields have no value), views through `view::probe`.
//!
//! Rules, each a SpecError (exit code 10) naming the spec:
//! - a spec file that is missing or that Gmsh cannot read; a .geo without `Background Field`; a
//!   view file without a view; an expression that does not parse (the message says where);
//! - a wanted size that is not finite or not positive (NaN, 0, negative), or that Gmsh reports as
//!   "no size" (1e22, e.g. a division by zero in an expression), naming the point;
//! - a point outside a view: a point that lies in no element of the view's surfaces (or volumes),
//!   not even within Gmsh's probe tolerance of 5% of an element in its reference coordinates, has
//!   no wanted size. Nothing is extrapolated further than that: a view must cover the mesh.
//!   A view written on the mesh itself always does (quad centroids lie inside their quads).
//!
//! Same spec and points give the same values bit for bit (Gmsh runs on one thread).

#include <cstddef>
#include <string>
#include <vector>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/core/vec3.h"

namespace quadlasso {

class GmshSession;
class GmshGeometry;

enum class SizeFieldKind { expression, geo, view };

//! The kind of a spec, from its form alone (no file is read): a name ending in .geo, .pos or
//! .msh (in any case) is a file, anything else an expression.
SizeFieldKind size_field_kind(const std::string& spec);
const char* to_string(SizeFieldKind k);

//! A size field read into a Gmsh session for the life of a run.
class SizeField {
 public:
  //! Reads `spec` into `session` (which must outlive this object). `geometry`, when given, is
  //! the `--geo` model in the same session: an expression and a fields-only .geo are evaluated in
  //! its model, so one model serves both. Throws SpecError (see the file comment).
  SizeField(GmshSession& session, const std::string& spec, const GmshGeometry* geometry = nullptr);
  SizeField(const SizeField&) = delete;
  SizeField& operator=(const SizeField&) = delete;

  SizeFieldKind kind() const { return kind_; }
  const std::string& spec() const { return spec_; }
  //! Whether the field is evaluated in the `--geo` model (an expression or a fields-only .geo).
  bool in_geometry_model() const { return in_geometry_model_; }

  //! The wanted size at each point, checked (see the file comment). Leaves the current Gmsh
  //! model as it found it.
  void evaluate(const std::vector<Vec3>& points, std::vector<double>& sizes) const;
  //! `evaluate` as the callback the coarsening driver takes; valid while this object lives.
  SizeFunction function() const;

  //! Time spent in evaluate, in seconds, and the points evaluated, since construction.
  double seconds() const { return seconds_; }
  std::size_t points_evaluated() const { return points_; }

 private:
  void evaluate_field(const std::vector<Vec3>& points, std::vector<double>& sizes) const;
  void evaluate_view(const std::vector<Vec3>& points, std::vector<double>& sizes) const;

  std::string spec_;
  SizeFieldKind kind_ = SizeFieldKind::expression;
  std::string model_;  // the Gmsh model holding the field or view
  bool in_geometry_model_ = false;
  int field_ = -1;     // field tag (expression, .geo)
  int view_ = -1;      // view tag (.pos, .msh)
  int step_ = 0;       // the view's time step
  mutable double seconds_ = 0;
  mutable std::size_t points_ = 0;
};

//! Per quad index of `m` (size quad_capacity()), 1 where the quad is too fine for the field: the
//! wanted size at its centroid is at least `trigger` times its own size (square root of its
//! area). The region `coarsen --size-field` starts from; for pictures.
std::vector<std::uint8_t> too_fine_quads(const QuadMesh& m, const SizeField& field, double trigger);

}  // namespace quadlasso
