#include "quadlasso/gmsh/gmsh_geometry.h"

#include <gmsh.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/gmsh/gmsh_session.h"

namespace quadlasso {

GmshOutcome gmsh_logged(const std::function<void()>& f) {
  GmshOutcome out;
  double abort_on_error = 2;
  try {
    gmsh::option::getNumber("General.AbortOnError", abort_on_error);
    gmsh::option::setNumber("General.AbortOnError", 0);
    // Restarting the logger empties it, so that only this call's messages are read back.
    gmsh::logger::stop();
    gmsh::logger::start();
  } catch (const std::string& s) {
    out.errors.push_back(s);
    return out;
  }
  try {
    f();
  } catch (const std::string& s) {
    out.errors.push_back(s);
  } catch (const char* s) {
    out.errors.push_back(s);
  }
  try {
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (const std::string& line : log)
      if (line.rfind("Error", 0) == 0) {
        const auto colon = line.find(": ");
        out.errors.push_back(colon == std::string::npos ? line : line.substr(colon + 2));
      }
    gmsh::option::setNumber("General.AbortOnError", abort_on_error);
  } catch (const std::string& s) {
    out.errors.push_back(s);
  }
  return out;
}

namespace {

std::atomic<int> g_models{0};

bool has_extension(const std::string& path, std::initializer_list<const char*> exts) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* x : exts)
    if (e == x) return true;
  return false;
}

// Samples per curve for the initial guess of a projection: enough that the nearest sample
// segment lies in the basin of the true closest point for the curves of a .geo model (lines,
// arcs, splines with a few bends).
constexpr int kSamples = 256;

}  // namespace

GmshGeometry::GmshGeometry(GmshSession& session, const std::string& geo_path) : path_(geo_path) {
  (void)session;  // its existence is the precondition: Gmsh is initialised and ours
  require_readable_file(geo_path);
  if (has_extension(geo_path, {".msh", ".pos"}))
    throw InputError(fmt::format("--geo {}: give the .geo model the mesh was made from; a mesh or view has only discrete "
                                 "curves, on which Gmsh's geometry queries give wrong answers",
                                 geo_path),
                     ExitCode::usage);

  model_ = fmt::format("quadlasso-geometry-{}", ++g_models);
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::add(model_);
    gmsh::merge(geo_path);
    // A .geo may switch Gmsh's terminal output on; we never print Gmsh's messages.
    gmsh::option::setNumber("General.Terminal", 0);
  });
  if (!o.ok()) throw GmshError(fmt::format("cannot read the model {}: {}", geo_path, o.last_error()));
  read_current_model();
}

std::unique_ptr<GmshGeometry> GmshGeometry::of_current_model(GmshSession& session, const std::string& name) {
  (void)session;
  std::unique_ptr<GmshGeometry> g(new GmshGeometry());
  g->path_ = name;
  std::vector<std::pair<int, int>> curves;
  bool discrete = false;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::getCurrent(g->model_);
    gmsh::model::getEntities(curves, 1);
    for (auto [dim, tag] : curves) {
      std::string type;
      gmsh::model::getType(dim, tag, type);
      discrete = discrete || type.rfind("Discrete", 0) == 0;
    }
  });
  if (!o.ok()) throw GmshError(fmt::format("cannot read the geometry of {}: {}", name, o.last_error()));
  if (discrete || curves.empty()) return nullptr;
  g->read_current_model();
  for (auto [dim, tag] : curves)
    if (!g->curves_.count(tag)) return nullptr;
  return g;
}

void GmshGeometry::read_current_model() {
  std::vector<std::pair<int, int>> curves, points, surfaces;
  std::vector<double> box;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::getEntities(curves, 1);
    gmsh::model::getEntities(points, 0);
    gmsh::model::getEntities(surfaces, 2);
    double x0, y0, z0, x1, y1, z1;
    gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
    box = {x0, y0, z0, x1, y1, z1};
  });
  if (!o.ok()) throw GmshError(fmt::format("cannot read the model {}: {}", path_, o.last_error()));
  if (curves.empty()) throw InputError(fmt::format("the model {} defines no curve", path_));
  for (auto [dim, tag] : surfaces) surfaces_.push_back(tag);
  std::sort(surfaces_.begin(), surfaces_.end());
  if (box.size() == 6) {
    const double d = std::sqrt((box[3] - box[0]) * (box[3] - box[0]) + (box[4] - box[1]) * (box[4] - box[1]) +
                               (box[5] - box[2]) * (box[5] - box[2]));
    if (std::isfinite(d) && d > 0) size_ = d;
  }

  // Sample every curve once, in one call per curve.
  const GmshOutcome s = gmsh_logged([&] {
    for (auto [dim, tag] : curves) {
      (void)dim;
      Curve c;
      std::vector<double> lo, hi;
      gmsh::model::getParametrizationBounds(1, tag, lo, hi);
      if (lo.size() != 1 || hi.size() != 1) continue;
      c.t0 = lo[0];
      c.t1 = hi[0];
      if (!std::isfinite(c.t0) || !std::isfinite(c.t1) || !(c.t1 > c.t0)) continue;
      c.t.resize(kSamples + 1);
      for (int i = 0; i <= kSamples; ++i) c.t[static_cast<std::size_t>(i)] = c.t0 + (c.t1 - c.t0) * i / kSamples;
      c.t.back() = c.t1;
      std::vector<double> xyz;
      gmsh::model::getValue(1, tag, c.t, xyz);
      if (xyz.size() != 3 * c.t.size()) continue;
      for (std::size_t i = 0; i < c.t.size(); ++i) c.p.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      std::string type;
      gmsh::model::getType(1, tag, type);
      const Vec3 a = c.p.front(), ab = c.p.back() - c.p.front();
      const double len = ab.norm();
      c.line = type == "Line";
      c.straight = c.line;
      if (!c.straight && len > 0) {
        c.straight = true;
        for (const Vec3& x : c.p) c.straight = c.straight && ((x - a) - (x - a).dot(ab) / (len * len) * ab).norm() <= 1e-12 * len;
      }
      curves_.emplace(tag, std::move(c));
    }
    for (auto [dim, tag] : points) {
      (void)dim;
      std::vector<double> xyz;
      gmsh::model::getValue(0, tag, {}, xyz);
      if (xyz.size() == 3) points_.emplace(tag, Vec3(xyz[0], xyz[1], xyz[2]));
    }
  });
  if (!s.ok()) throw GmshError(fmt::format("cannot read the curves of {}: {}", path_, s.last_error()));
}

void GmshGeometry::make_current() const {
  const GmshOutcome o = gmsh_logged([&] { gmsh::model::setCurrent(model_); });
  if (!o.ok()) throw GmshError(fmt::format("the model {} is no longer open in Gmsh: {}", path_, o.last_error()));
}

bool GmshGeometry::straight(int curve) const {
  auto it = curves_.find(curve);
  return it != curves_.end() && it->second.straight;
}

std::vector<int> GmshGeometry::curves() const {
  std::vector<int> out;
  for (const auto& [tag, c] : curves_) out.push_back(tag);
  return out;
}

CurvePoint GmshGeometry::project_to_curve(int curve, const Vec3& p) const {
  CurvePoint best;
  best.p = p;
  auto it = curves_.find(curve);
  if (it == curves_.end() || !p.allFinite()) return best;
  const Curve& c = it->second;
  if (c.line) {
    // An affine C(t): the closest point's parameter is the clamped projection on the chord, and
    // one value of Gmsh's puts the point on the curve.
    const Vec3 a0 = c.p.front(), ab = c.p.back() - c.p.front();
    const double len2 = ab.squaredNorm();
    if (len2 > 0) {
      const double s = std::clamp((p - a0).dot(ab) / len2, 0.0, 1.0);
      const double t = s == 0.0 ? c.t0 : s == 1.0 ? c.t1 : c.t0 + s * (c.t1 - c.t0);
      std::vector<double> x;
      const std::lock_guard<std::mutex> lock(gmsh_mutex_);
      try {
        std::string current;
        gmsh::model::getCurrent(current);
        if (current != model_) gmsh::model::setCurrent(model_);
        gmsh::model::getValue(1, curve, std::vector<double>{t}, x);
      } catch (const std::string& e) {
        throw GmshError(fmt::format("Gmsh cannot evaluate curve {} of {}: {}", curve, path_, e));
      }
      if (x.size() == 3 && std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2])) {
        best.p = Vec3(x[0], x[1], x[2]);
        best.u = t;
      }
      return best;
    }
  }

  // The nearest sample segment gives a bracket around the closest point: its two neighbouring
  // segments.
  std::size_t seg = 0;
  double seg_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < c.p.size(); ++i) {
    const Vec3 ab = c.p[i + 1] - c.p[i];
    const double len2 = ab.squaredNorm();
    const double s = len2 > 0 ? std::clamp((p - c.p[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (c.p[i] + s * ab - p).squaredNorm();
    if (d < seg_d) {
      seg_d = d;
      seg = i;
    }
  }
  double a = c.t[seg > 0 ? seg - 1 : 0];
  double b = c.t[std::min(seg + 2, c.t.size() - 1)];

  // g(t) = (C(t) - p) . C'(t), half the derivative of the squared distance: its root is the
  // closest point. C' by central differences of Gmsh's exact values, because the built-in
  // kernel's own derivatives are finite differences too (their direction is off by about 4e-8 on
  // an arc, and its second derivatives are unusable); the step is the one that balances
  // truncation and rounding error. The root is found by Brent's method, which needs no g'.
  const double range = c.t1 - c.t0;
  const double h = 6e-6 * range;
  std::vector<double> x;
  auto value = [&](double tt) {
    gmsh::model::getValue(1, curve, std::vector<double>{tt}, x);
    return x.size() == 3 ? Vec3(x[0], x[1], x[2]) : Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  };
  auto g = [&](double tt) {
    const double lo = std::max(c.t0, tt - h), hi = std::min(c.t1, tt + h);
    return (value(tt) - p).dot((value(hi) - value(lo)) / (hi - lo));
  };
  double t = 0;
  const std::lock_guard<std::mutex> lock(gmsh_mutex_);

  try {
    // Size-field evaluation may have made another model current: projections need this one.
    std::string current;
    gmsh::model::getCurrent(current);
    if (current != model_) gmsh::model::setCurrent(model_);
    double ga = g(a), gb = g(b);
    if (!std::isfinite(ga) || !std::isfinite(gb)) return best;
    if (ga >= 0 && gb <= 0) {
      // Both ends lean outwards (the bracket holds a distance maximum): the nearer end.
      t = (value(a) - p).squaredNorm() <= (value(b) - p).squaredNorm() ? a : b;
    } else if (ga >= 0) {
      t = a;
    } else if (gb <= 0) {
      t = b;
    } else {
      // Brent's zeroin on [a, b] with g(a) < 0 < g(b).
      const double tol = 2 * std::numeric_limits<double>::epsilon() * std::max({std::abs(c.t0), std::abs(c.t1), range});
      double cc = b, gc = gb, d = b - a, e = d;
      for (int iter = 0; iter < 100; ++iter) {
        if ((gb > 0 && gc > 0) || (gb < 0 && gc < 0)) {
          cc = a;
          gc = ga;
          e = d = b - a;
        }
        if (std::abs(gc) < std::abs(gb)) {
          a = b;
          b = cc;
          cc = a;
          ga = gb;
          gb = gc;
          gc = ga;
        }
        const double tol1 = 2 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * tol;
        const double xm = 0.5 * (cc - b);
        if (std::abs(xm) <= tol1 || gb == 0) break;
        if (std::abs(e) >= tol1 && std::abs(ga) > std::abs(gb)) {
          const double s = gb / ga;
          double pp, q;
          if (a == cc) {
            pp = 2 * xm * s;
            q = 1 - s;
          } else {
            const double qq = ga / gc, r = gb / gc;
            pp = s * (2 * xm * qq * (qq - r) - (b - a) * (r - 1));
            q = (qq - 1) * (r - 1) * (s - 1);
          }
          if (pp > 0) q = -q;
          pp = std::abs(pp);
          if (2 * pp < std::min(3 * xm * q - std::abs(tol1 * q), std::abs(e * q))) {
            e = d;
            d = pp / q;
          } else {
            d = xm;
            e = d;
          }
        } else {
          d = xm;
          e = d;
        }
        a = b;
        ga = gb;
        b += std::abs(d) > tol1 ? d : std::copysign(tol1, xm);
        gb = g(b);
        if (!std::isfinite(gb)) break;
      }
      t = b;
    }
    best.p = value(t);
  } catch (const std::string& s) {
    throw GmshError(fmt::format("Gmsh cannot evaluate curve {} of {}: {}", curve, path_, s));
  }
  if (!best.p.allFinite()) {
    best.p = p;
    return best;
  }
  best.u = t;
  return best;
}

SurfacePoint GmshGeometry::project_to_surface(int surface, const Vec3& p) const {
  SurfacePoint out;
  out.p = p;
  if (!std::binary_search(surfaces_.begin(), surfaces_.end(), surface) || !p.allFinite()) return out;
  std::vector<double> uv, xyz, n;
  // Coarsening projects from several threads; Gmsh's API is not thread-safe.
  const std::lock_guard<std::mutex> lock(gmsh_mutex_);
  try {
    std::string current;
    gmsh::model::getCurrent(current);
    if (current != model_) gmsh::model::setCurrent(model_);
    gmsh::model::getParametrization(2, surface, {p.x(), p.y(), p.z()}, uv);
    if (uv.size() != 2) return out;
    gmsh::model::getValue(2, surface, uv, xyz);
    gmsh::model::getNormal(surface, uv, n);
  } catch (const std::string& s) {
    throw GmshError(fmt::format("Gmsh cannot evaluate surface {} of {}: {}", surface, path_, s));
  }
  if (xyz.size() != 3 || n.size() != 3) return out;
  const Vec3 x(xyz[0], xyz[1], xyz[2]), nn(n[0], n[1], n[2]);
  const double len = nn.norm();
  if (!x.allFinite() || !(len > 0) || !std::isfinite(len)) return out;
  out.p = x;
  out.n = nn / len;
  out.ok = true;
  return out;
}

void GmshGeometry::check_mesh(const QuadMesh& m, const std::string& mesh_name) const {
  const double tol = 1e-6 * size_;
  for (const auto& [s, info] : m.surfaces())
    if (info.shape && !std::binary_search(surfaces_.begin(), surfaces_.end(), s))
      throw InputError(fmt::format("{} has quads on curved surface {}, which the model {} does not have: give the .geo the "
                                   "mesh was made from",
                                   mesh_name, s, path_));
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l) || curves_.count(m.curve(l))) continue;
    throw InputError(fmt::format("{} has line elements on curve {}, which the model {} does not have: give the .geo the "
                                 "mesh was made from",
                                 mesh_name, m.curve(l), path_));
  }
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (m.is_deleted(v)) continue;
    const NodeClass& c = m.classification(v);
    const Vec3& p = m.position(v);
    if (c.dim == GeomDim::curve) {
      if (!curves_.count(c.entity))
        throw InputError(fmt::format("{} has nodes on curve {}, which the model {} does not have: give the .geo the mesh "
                                     "was made from",
                                     mesh_name, c.entity, path_));
      const double d = (project_to_curve(c.entity, p).p - p).norm();
      if (!(d <= tol))
        throw InputError(fmt::format("node {} of {} lies {:.3g} away from curve {} of the model {}: the mesh was not made "
                                     "from this model",
                                     m.tag(v), mesh_name, d, c.entity, path_));
    } else if (c.dim == GeomDim::point) {
      auto it = points_.find(c.entity);
      if (it == points_.end())
        throw InputError(fmt::format("{} has a node on model point {}, which the model {} does not have: give the .geo the "
                                     "mesh was made from",
                                     mesh_name, c.entity, path_));
      const double d = (it->second - p).norm();
      if (!(d <= tol))
        throw InputError(fmt::format("node {} of {} lies {:.3g} away from point {} of the model {}: the mesh was not made "
                                     "from this model",
                                     m.tag(v), mesh_name, d, c.entity, path_));
    } else if (m.surface_info(c.entity).shape) {
      const SurfacePoint sp = project_to_surface(c.entity, p);
      const double d = sp.ok ? (sp.p - p).norm() : std::numeric_limits<double>::infinity();
      if (!(d <= tol))
        throw InputError(fmt::format("node {} of {} lies {:.3g} away from surface {} of the model {}: the mesh was not made "
                                     "from this model",
                                     m.tag(v), mesh_name, d, c.entity, path_));
    }
  }
}

}  // namespace quadlasso
