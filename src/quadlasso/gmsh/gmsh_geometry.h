#pragma once
//! \file gmsh_geometry.h
//! Exact model geometry for coarsening (`--geo MODEL.geo`): the model's curves, read by Gmsh
//! from the .geo the mesh was made from, behind the `Geometry` interface of core/geometry.h.
//!
//! Why not the mesh itself: a merged `.msh` has only discrete entities, and Gmsh's geometry
//! queries on those return garbage silently (GMSH-NOTES). Why not `gmsh::model::getClosestPoint`
//! for every projection: in Gmsh 4.8 it costs about 100 µs a point and stops about 1e-8 short of
//! the orthogonal projection; the algorithm projects a curve node at every smoothing sweep of
//! every trial pull. The projection here samples each curve once through Gmsh and then solves
//! (C(t) - p) . C'(t) = 0 by a safeguarded Newton iteration on Gmsh's exact curve values and
//! derivatives (about 0.2 µs each): the point returned is Gmsh's own C(t), so it lies on the
//! curve, and t is the model's parameter.
//!
//! Gmsh keeps global state: the model lives in a `GmshSession` that must outlive this object,
//! and a size field (gmsh/size_field.h) can be evaluated in the same session, even in the same
//! model (for a field that refers to the model's curves).

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "quadlasso/core/geometry.h"

namespace quadlasso {

class GmshSession;

//! The errors Gmsh logged while a function ran (see gmsh_logged).
struct GmshOutcome {
  std::vector<std::string> errors;  //!< Gmsh's error lines, without their "Error: " prefix
  bool ok() const { return errors.empty(); }
  //! The most telling error: Gmsh often logs details first and its summary last.
  std::string last_error() const { return errors.empty() ? std::string() : errors.back(); }
};

//! Runs f() with Gmsh's errors logged rather than thrown (General.AbortOnError = 0, restored
//! afterwards) and returns what it logged; an error Gmsh throws anyway is returned the same way.
//! Needed because Gmsh 4.8's default (throw std::string at the first error) ends the process
//! when the error comes from inside field evaluation: a MathEval expression that does not parse
//! throws through a frame that cannot unwind (std::terminate). Clears Gmsh's message log.
GmshOutcome gmsh_logged(const std::function<void()>& f);

//! A .geo model open in a Gmsh session, as exact curve geometry.
class GmshGeometry : public Geometry {
 public:
  //! Reads `geo_path` into a new model of `session`. Throws InputError (input_missing) when the
  //! file is missing or unreadable (Gmsh's `open` of a missing file is silent), InputError when it
  //! is a mesh or view rather than a model or defines no curve, and GmshError with Gmsh's message
  //! when Gmsh cannot read it (a syntax error).
  GmshGeometry(GmshSession& session, const std::string& geo_path);
  //! The geometry of Gmsh's current model, as it is (nothing is read): for a model opened from
  //! a .geo or built through the API. Null when the model has a curve without exact geometry
  //! (a discrete curve, as a model opened from a .msh has) or without a parametrization: the
  //! mesh's own polylines must serve then. `name` names the model in messages.
  static std::unique_ptr<GmshGeometry> of_current_model(GmshSession& session, const std::string& name);
  GmshGeometry(const GmshGeometry&) = delete;
  GmshGeometry& operator=(const GmshGeometry&) = delete;

  //! The orthogonal projection of p onto model curve `curve` (the closest point of the curve,
  //! its end points included) and its parameter. Returns p itself with u NaN for a curve the model
  //! does not have. May be called from several threads (Gmsh is called under a lock).
  CurvePoint project_to_curve(int curve, const Vec3& p) const override;
  bool exact() const override { return true; }
  //! A curve Gmsh calls a "Line", or whose samples all lie on the segment between its ends.
  bool straight(int curve) const override;
  //! The orthogonal projection of p onto model surface `surface` (Gmsh's reparametrisation of p,
  //! `getParametrization`, which is the closest point for OpenCASCADE faces; the point returned is
  //! Gmsh's own S(u, v), so it lies on the surface) and Gmsh's normal there. About 50 µs a call:
  //! used only for nodes of curved surfaces. May be called from several threads (Gmsh is called
  //! under a lock).
  SurfacePoint project_to_surface(int surface, const Vec3& p) const override;

  //! Refuses (InputError, input_format) a mesh that was not made from this model: a node or line
  //! element on a curve the model lacks, a node on a model point it lacks, a curved surface the
  //! model lacks, or a node farther than 1e-6 times the model's size from the curve, point or
  //! curved surface it is classified on. `mesh_name` names the mesh in the message.
  void check_mesh(const QuadMesh& m, const std::string& mesh_name) const;

  const std::string& path() const { return path_; }
  //! The name of the Gmsh model it lives in.
  const std::string& model_name() const { return model_; }
  //! Makes its model Gmsh's current one (fields, plugins and geometry queries use the current
  //! model).
  void make_current() const;
  //! The model's curve tags, increasing.
  std::vector<int> curves() const;
  //! The diagonal of the model's bounding box.
  double size() const { return size_; }

 private:
  GmshGeometry() = default;
  // Reads the current model's curves and points (the model is model_).
  void read_current_model();

  struct Curve {
    double t0 = 0, t1 = 0;
    std::vector<double> t;   // sample parameters, increasing
    std::vector<Vec3> p;     // the curve at those parameters
    bool straight = false;
    bool line = false;       // Gmsh calls it a "Line": C(t) is affine in t
  };
  std::string path_, model_;
  // Coarsening projects from several threads; Gmsh's API is not thread-safe.
  mutable std::mutex gmsh_mutex_;
  std::map<int, Curve> curves_;
  std::map<int, Vec3> points_;
  std::vector<int> surfaces_;  // the model's surface tags, increasing
  double size_ = 1;
};

}  // namespace quadlasso
