#include "quadlasso/gmsh/size_field.h"

#include <gmsh.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/io/atomic_file.h"

namespace quadlasso {

namespace {

std::atomic<int> g_fields{0};

// Gmsh's "no size" value (MAX_LC): what a field returns where it has no value, e.g. a MathEval
// expression dividing by zero or a Distance field that was never initialised.
constexpr double kNoSize = 1e22;

// Gmsh's probe tolerance for points just outside a view, in element reference coordinates.
constexpr double kProbeTolerance = 0.05;

std::string lower_extension(const std::string& spec) {
  std::string e = std::filesystem::path(spec).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

// The spec as messages name it: an expression in quotes, a file as it is.
std::string spec_name(const std::string& spec, SizeFieldKind k) { return k == SizeFieldKind::expression ? "'" + spec + "'" : spec; }

std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x(), p.y(), p.z()); }

// A size as the message shows it: "nan" whatever the sign bit of the NaN.
std::string value_text(double w) { return std::isnan(w) ? std::string("nan") : fmt::format("{}", w); }

// Restores Gmsh's current model on scope exit: evaluating a field switches to the field's model,
// and the --geo model must stay current for the projections that follow.
class CurrentModelGuard {
 public:
  CurrentModelGuard() {
    try {
      gmsh::model::getCurrent(name_);
    } catch (const std::string&) {
    }
  }
  CurrentModelGuard(const CurrentModelGuard&) = delete;
  CurrentModelGuard& operator=(const CurrentModelGuard&) = delete;
  ~CurrentModelGuard() {
    try {
      std::string now;
      gmsh::model::getCurrent(now);
      if (now != name_) gmsh_logged([&] { gmsh::model::setCurrent(name_); });
    } catch (...) {
    }
  }

 private:
  std::string name_;
};

// A readable file, or SpecError.
void require_file(const std::string& spec) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(spec, ec)) throw SpecError(fmt::format("cannot read the size field {}: no such file", spec));
  if (fs::is_directory(spec, ec)) throw SpecError(fmt::format("cannot read the size field {}: it is a folder", spec));
  std::ifstream probe(spec);
  if (!probe) throw SpecError(fmt::format("cannot read the size field {}: permission denied", spec));
}

// The message of a MathEval parse error as Gmsh 4.8 logs it: a line "Error [mathex::...()]: WHY",
// the expression, then a line with a caret under the failing character.
std::string matheval_error(const GmshOutcome& o) {
  std::string why, where;
  for (std::size_t i = 0; i < o.errors.size(); ++i) {
    const std::string& e = o.errors[i];
    if (e.find("[mathex::") != std::string::npos && why.empty()) {
      const auto c = e.find("]: ");
      why = c == std::string::npos ? e : e.substr(c + 3);
      if (i + 2 < o.errors.size()) {
        const auto caret = o.errors[i + 2].find('^');
        if (caret != std::string::npos) where = fmt::format(" at character {}", caret + 1);
      }
    }
  }
  if (why.empty()) return o.last_error();
  if (why == "unknow error") why = "parse error";  // mathex's own wording
  return fmt::format("Gmsh's MathEval parser stopped{}: {}", where, why);
}

// Whether a Gmsh outcome says a MathEval expression does not parse.
bool is_parse_error(const GmshOutcome& o) {
  for (const std::string& e : o.errors)
    if (e.find("invalid matheval expression") != std::string::npos) return true;
  return false;
}

// The fields of the current model as its .geo writer writes them (the 4.8 API has no getter for
// the background field or a field's options): the background field's tag, and every entity a
// field's list options refer to (a Distance field's curves, say).
struct FieldFacts {
  int background = -1;
  struct Ref {
    int field, dim, tag;
  };
  std::vector<Ref> refs;
};

FieldFacts fields_of_current_model() {
  FieldFacts f;
  TemporaryFolder tmp;
  const std::string path = tmp.file("fields.geo_unrolled");
  const GmshOutcome o = gmsh_logged([&] { gmsh::write(path); });
  if (!o.ok()) return f;
  std::ifstream in(path);
  std::string line;
  static const std::regex background(R"(^\s*Background\s+Field\s*=\s*(\d+)\s*;)");
  static const std::regex list(
      R"(^\s*Field\[(\d+)\]\.(PointsList|NodesList|CurvesList|EdgesList|SurfacesList|FacesList|VolumesList|RegionsList)\s*=\s*\{([^}]*)\})");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, background)) {
      f.background = std::stoi(m[1].str());
    } else if (std::regex_search(line, m, list)) {
      const std::string what = m[2].str();
      const int dim = what[0] == 'P' || what[0] == 'N' ? 0 : what[0] == 'C' || what[0] == 'E' ? 1 : what[0] == 'S' || what[0] == 'F' ? 2 : 3;
      std::string items = m[3].str();
      std::replace(items.begin(), items.end(), ',', ' ');
      std::istringstream is(items);
      double tag = 0;
      while (is >> tag) f.refs.push_back({std::stoi(m[1].str()), dim, static_cast<int>(tag)});
    }
  }
  return f;
}

const char* entity_word(int dim) { return dim == 0 ? "point" : dim == 1 ? "curve" : dim == 2 ? "surface" : "volume"; }

}  // namespace

SizeFieldKind size_field_kind(const std::string& spec) {
  const std::string e = lower_extension(spec);
  if (e == ".geo") return SizeFieldKind::geo;
  if (e == ".pos" || e == ".msh") return SizeFieldKind::view;
  return SizeFieldKind::expression;
}

const char* to_string(SizeFieldKind k) {
  switch (k) {
    case SizeFieldKind::expression: return "expression";
    case SizeFieldKind::geo: return "geo";
    case SizeFieldKind::view: return "view";
  }
  return "?";
}

SizeField::SizeField(GmshSession& session, const std::string& spec, const GmshGeometry* geometry)
    : spec_(spec), kind_(size_field_kind(spec)) {
  (void)session;  // its existence is the precondition: Gmsh is initialised and ours
  CurrentModelGuard keep;
  const std::string own_model = fmt::format("quadlasso-size-field-{}", ++g_fields);

  if (kind_ == SizeFieldKind::expression) {
    if (spec.find_first_not_of(" \t") == std::string::npos) throw SpecError("the size field is an empty expression");
    if (geometry) {
      model_ = geometry->model_name();
      in_geometry_model_ = true;
    } else {
      model_ = own_model;
    }
    // MathEval parses its expression at the first evaluation: one point tells whether it parses
    // (an error at that point, such as a division by zero, is not a parse error and is left to
    // the real evaluation).
    std::vector<double> probe;
    const GmshOutcome o = gmsh_logged([&] {
      if (in_geometry_model_) gmsh::model::setCurrent(model_);
      else gmsh::model::add(model_);
      field_ = gmsh::model::mesh::field::add("MathEval");
      gmsh::model::mesh::field::setString(field_, "F", spec);
    });
    if (!o.ok()) throw SpecError(fmt::format("the size field '{}' cannot be set up in Gmsh ({})", spec, o.last_error()));
    const GmshOutcome parse = gmsh_logged([&] {
      gmsh::model::setCurrent(model_);
      const int v = gmsh::view::add("quadlasso-parse");
      gmsh::view::addListData(v, "SP", 1, {0, 0, 0, 0});
      gmsh::plugin::setNumber("MeshSizeFieldView", "MeshSizeField", field_);
      gmsh::plugin::setNumber("MeshSizeFieldView", "View", gmsh::view::getIndex(v));
      gmsh::plugin::setNumber("MeshSizeFieldView", "Component", 0);
      gmsh::plugin::run("MeshSizeFieldView");
      gmsh::view::remove(v);
    });
    if (is_parse_error(parse))
      throw SpecError(fmt::format("the size field '{}' is not a .geo, .pos or .msh file, nor a Gmsh MathEval expression in "
                                  "x, y, z ({})",
                                  spec, matheval_error(parse)));
    return;
  }

  require_file(spec);
  if (kind_ == SizeFieldKind::geo) {
    // Read into a model of its own first: whether it defines geometry decides where it is
    // evaluated. Reading a script that Merges the model into the model itself would define every
    // entity twice (Gmsh 4.8 crashes on that: double free).
    std::vector<std::pair<int, int>> entities;
    const GmshOutcome o = gmsh_logged([&] {
      gmsh::model::add(own_model);
      gmsh::merge(spec);
      gmsh::option::setNumber("General.Terminal", 0);
      gmsh::model::getEntities(entities, -1);
    });
    if (!o.ok()) throw SpecError(fmt::format("cannot read the size field {}: {}", spec, o.last_error()));
    const FieldFacts facts = fields_of_current_model();
    field_ = facts.background;
    if (field_ < 0) throw SpecError(fmt::format("the size field {} sets no Background Field", spec));
    model_ = own_model;
    if (entities.empty() && geometry) {
      // Fields only: read it again into the --geo model, where its fields find the curves.
      const GmshOutcome again = gmsh_logged([&] {
        gmsh::model::remove();
        gmsh::model::setCurrent(geometry->model_name());
        gmsh::merge(spec);
        gmsh::option::setNumber("General.Terminal", 0);
      });
      if (!again.ok())
        throw SpecError(fmt::format("cannot read the size field {} into the model {}: {}", spec, geometry->path(),
                                    again.last_error()));
      model_ = geometry->model_name();
      in_geometry_model_ = true;
    }
    // A field on an entity that is not there measures nothing, silently (a Distance field with no
    // curve is 1e22 everywhere, and a Threshold on it its LcMax).
    std::vector<std::pair<int, int>> present;
    gmsh_logged([&] {
      gmsh::model::setCurrent(model_);
      gmsh::model::getEntities(present, -1);
    });
    for (const FieldFacts::Ref& r : facts.refs)
      if (std::find(present.begin(), present.end(), std::make_pair(r.dim, r.tag)) == present.end())
        throw SpecError(fmt::format("the size field {}: field {} refers to {} {}, which {}", spec, r.field, entity_word(r.dim), r.tag,
                                    in_geometry_model_ ? "the model " + geometry->path() + " does not have"
                                    : geometry         ? "it does not define: Merge or Include the model in it"
                                                       : "it does not define: Merge or Include the model in it, or give --geo MODEL.geo"));
    // Distance fields (and Threshold fields on them) are initialised by meshing: without the
    // curve mesh they have no value (1e22).
    const GmshOutcome mesh1 = gmsh_logged([&] {
      gmsh::model::setCurrent(model_);
      gmsh::model::mesh::generate(1);
    });
    if (!mesh1.ok())
      throw SpecError(fmt::format("cannot mesh the curves of the size field {} (its Distance fields need them): {}", spec,
                                  mesh1.last_error()));
    return;
  }

  // A view.
  std::vector<int> before, after;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::view::getTags(before);
    gmsh::model::add(own_model);
    gmsh::merge(spec);
    gmsh::view::getTags(after);
  });
  if (!o.ok()) throw SpecError(fmt::format("cannot read the size field {}: {}", spec, o.last_error()));
  for (int t : after)
    if (std::find(before.begin(), before.end(), t) == before.end()) {
      view_ = t;
      break;
    }
  if (view_ < 0)
    throw SpecError(fmt::format("the size field {} holds no post-processing view{}", spec,
                                lower_extension(spec) == ".msh" ? " ($NodeData or $ElementData)" : ""));
  model_ = own_model;
  double steps = 1;
  const GmshOutcome s = gmsh_logged([&] {
    gmsh::option::getNumber(fmt::format("View[{}].NbTimeStep", gmsh::view::getIndex(view_)), steps);
  });
  if (s.ok() && steps >= 1) step_ = static_cast<int>(steps) - 1;
}

void SizeField::evaluate(const std::vector<Vec3>& points, std::vector<double>& sizes) const {
  const auto t0 = std::chrono::steady_clock::now();
  sizes.assign(points.size(), 0.0);
  if (!points.empty()) {
    CurrentModelGuard keep;
    if (kind_ == SizeFieldKind::view) evaluate_view(points, sizes);
    else evaluate_field(points, sizes);
  }
  points_ += points.size();
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

SizeFunction SizeField::function() const {
  return [this](const std::vector<Vec3>& points, std::vector<double>& sizes) { evaluate(points, sizes); };
}

void SizeField::evaluate_field(const std::vector<Vec3>& points, std::vector<double>& sizes) const {
  // One list view of scalar points ("SP": x, y, z, value), evaluated in place by the plugin.
  std::vector<double> data;
  data.reserve(4 * points.size());
  for (const Vec3& p : points) {
    data.push_back(p.x());
    data.push_back(p.y());
    data.push_back(p.z());
    data.push_back(0.0);
  }
  std::vector<std::string> types;
  std::vector<int> counts;
  std::vector<std::vector<double>> out;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::setCurrent(model_);
    const int v = gmsh::view::add("quadlasso-points");
    gmsh::view::addListData(v, "SP", static_cast<int>(points.size()), data);
    gmsh::plugin::setNumber("MeshSizeFieldView", "MeshSizeField", field_);
    gmsh::plugin::setNumber("MeshSizeFieldView", "View", gmsh::view::getIndex(v));
    gmsh::plugin::setNumber("MeshSizeFieldView", "Component", 0);
    gmsh::plugin::run("MeshSizeFieldView");
    gmsh::view::getListData(v, types, counts, out);
    gmsh::view::remove(v);
  });
  const std::vector<double>* values = nullptr;
  for (std::size_t k = 0; k < types.size(); ++k)
    if (types[k] == "SP" && k < counts.size() && static_cast<std::size_t>(counts[k]) == points.size() &&
        k < out.size() && out[k].size() == 4 * points.size())
      values = &out[k];
  if (!values)
    throw SpecError(fmt::format("Gmsh could not evaluate the size field {}{}", spec_name(spec_, kind_),
                                o.ok() ? std::string() : ": " + o.last_error()));
  const std::string gmsh_says = o.ok() ? std::string() : fmt::format(" (Gmsh: {})", o.last_error());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double w = (*values)[4 * i + 3];
    if (std::isfinite(w) && w >= kNoSize)
      throw SpecError(fmt::format("the size field {} has no value at {}{}", spec_name(spec_, kind_), point_text(points[i]),
                                  gmsh_says.empty() ? " (Gmsh gave its no-size value 1e22)" : gmsh_says));
    if (!std::isfinite(w) || !(w > 0))
      throw SpecError(fmt::format("the size field {} is {} at {}: a wanted size must be finite and positive{}",
                                  spec_name(spec_, kind_), value_text(w),
                                  point_text(points[i]), gmsh_says));
    sizes[i] = w;
  }
}

void SizeField::evaluate_view(const std::vector<Vec3>& points, std::vector<double>& sizes) const {
  std::size_t outside = points.size(), bad = points.size(), components = 1;
  const GmshOutcome o = gmsh_logged([&] {
    std::vector<double> v;
    const std::vector<double> none;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3& p = points[i];
      // Surfaces, then volumes; then the same with the probe tolerance.
      for (int attempt = 0; attempt < 4; ++attempt) {
        const double tol = attempt < 2 ? 0.0 : kProbeTolerance;
        const int dim = attempt % 2 == 0 ? 2 : 3;
        gmsh::view::probe(view_, p.x(), p.y(), p.z(), v, step_, -1, false, tol, none, none, none, dim);
        if (!v.empty()) break;
      }
      if (v.empty()) {
        outside = i;
        return;
      }
      if (v.size() != 1) {
        components = v.size();
        bad = i;
        return;
      }
      sizes[i] = v[0];
      if (!std::isfinite(v[0]) || !(v[0] > 0)) {
        bad = i;
        return;
      }
    }
  });
  if (!o.ok()) throw SpecError(fmt::format("Gmsh could not probe the size field {}: {}", spec_, o.last_error()));
  if (outside < points.size())
    throw SpecError(fmt::format("the size field {} has no value at {}: the point is outside the view's elements", spec_,
                                point_text(points[outside])));
  if (bad < points.size()) {
    if (components != 1)
      throw SpecError(fmt::format("the size field {} is not a scalar view ({} values at {})", spec_, components,
                                  point_text(points[bad])));
    throw SpecError(fmt::format("the size field {} is {} at {}: a wanted size must be finite and positive", spec_, value_text(sizes[bad]),
                                point_text(points[bad])));
  }
}

std::vector<std::uint8_t> too_fine_quads(const QuadMesh& m, const SizeField& field, double trigger) {
  return too_fine_quads(m, SizeFieldOptions{field.function(), trigger});
}

}  // namespace quadlasso
