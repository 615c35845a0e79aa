//! The Python module `quadlasso`: coarsening and restoring inside Gmsh scripts, and on meshes held
//! as numpy arrays. A thin layer over the library: the Gmsh model in place through
//! gmsh/model_run.h, arrays through the document model (io/msh_convert.h) and run/coarsen_run.h.
//! What this file adds is Python's: argument conversion, size fields given as callables, the
//! reports as dicts, the project's errors as Python exceptions, warnings, Ctrl-C between passes.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/model_run.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"
#include "quadlasso/run/coarsen_run.h"
#include "quadlasso/run/report_json.h"

#ifndef QUADLASSO_VERSION
#define QUADLASSO_VERSION "unknown"
#endif

namespace py = pybind11;
using namespace pybind11::literals;

namespace quadlasso::python {

namespace {

// ------------------------------------------------------------------------------------ errors

struct ExceptionTypes {
  PyObject* error = nullptr;     // quadlasso.Error
  PyObject* input = nullptr;     // InputError (also ValueError)
  PyObject* spec = nullptr;      // SpecError
  PyObject* topology = nullptr;  // TopologyError
  PyObject* gmsh = nullptr;      // GmshError (also RuntimeError)
  PyObject* log = nullptr;       // LogError
  PyObject* output = nullptr;    // OutputError (also OSError)
  PyObject* coarsen = nullptr;   // CoarsenError
  PyObject* warning = nullptr;   // QuadlassoWarning (a UserWarning)
};
ExceptionTypes g_types;

PyObject* new_type(py::module_& m, const char* name, const char* doc, std::vector<PyObject*> bases) {
  const std::string qualified = std::string("quadlasso.") + name;
  py::tuple b(bases.size());
  for (std::size_t i = 0; i < bases.size(); ++i) b[i] = py::reinterpret_borrow<py::object>(bases[i]);
  PyObject* t = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, b.ptr(), nullptr);
  if (!t) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(t));
  return t;
}

void register_exceptions(py::module_& m) {
  g_types.error = new_type(m, "Error",
                           "A quadlasso error: the one-line message of the `quadlasso` command, and `exit_code`, the "
                           "command's exit code for it (README).",
                           {PyExc_Exception});
  g_types.input = new_type(m, "InputError", "A bad argument, or an input that cannot be used (exit codes 2, 3, 4).",
                           {g_types.error, PyExc_ValueError});
  g_types.spec = new_type(m, "SpecError", "A region or size-field specification is malformed or selects nothing (exit code 10).",
                          {g_types.input});
  g_types.topology = new_type(m, "TopologyError", "The mesh is not a valid all-quad mesh quadlasso can work on (exit code 5).",
                              {g_types.error});
  g_types.gmsh = new_type(m, "GmshError", "Gmsh reported an error (exit code 6).", {g_types.error, PyExc_RuntimeError});
  g_types.log = new_type(m, "LogError", "A coarsening log is corrupt or belongs to another mesh (exit code 8).", {g_types.error});
  g_types.output = new_type(m, "OutputError", "An output could not be written (exit code 7).", {g_types.error, PyExc_OSError});
  g_types.coarsen = new_type(m, "CoarsenError", "Coarsening could not produce a valid mesh (exit code 9).", {g_types.error});
  g_types.warning = new_type(m, "QuadlassoWarning", "What `quadlasso` prints as a warning (e.g. a goal not reached).",
                             {PyExc_UserWarning});

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyObject* type = g_types.error;
      if (dynamic_cast<const SpecError*>(&e)) type = g_types.spec;
      else if (dynamic_cast<const InputError*>(&e)) type = g_types.input;
      else if (dynamic_cast<const TopologyError*>(&e)) type = g_types.topology;
      else if (dynamic_cast<const GmshError*>(&e)) type = g_types.gmsh;
      else if (dynamic_cast<const LogError*>(&e)) type = g_types.log;
      else if (dynamic_cast<const OutputError*>(&e)) type = g_types.output;
      else if (e.code() == ExitCode::coarsen_failed) type = g_types.coarsen;
      const std::string message = e.code() == ExitCode::internal ? fmt::format("internal error: {}", e.what()) : e.what();
      PyObject* instance = PyObject_CallFunction(type, "s", message.c_str());
      if (!instance) return;  // the call set its own error
      PyObject* code = PyLong_FromLong(static_cast<long>(e.code()));
      PyObject_SetAttrString(instance, "exit_code", code);
      Py_XDECREF(code);
      PyErr_SetObject(type, instance);
      Py_DECREF(instance);
    }
  });
}

void warn(const std::string& message) {
  if (PyErr_WarnEx(g_types.warning, message.c_str(), 2) < 0) throw py::error_already_set();
}

// -------------------------------------------------------------------------------- conversions

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(to_python(x));
      return std::move(l);
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
      return std::move(d);
    }
    default: return py::none();
  }
}

// A path argument: str or os.PathLike; "" for None.
std::string path_of(const py::object& o, const char* what) {
  if (o.is_none()) return {};
  py::object p = py::module_::import("os").attr("fspath")(o);
  if (!py::isinstance<py::str>(p))
    throw InputError(fmt::format("{} must be a path given as str, not bytes", what), ExitCode::usage);
  return p.cast<std::string>();
}

// Raises KeyboardInterrupt (through pybind11) when Ctrl-C was pressed: called between passes.
void check_signals() {
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p.x(), p.y(), p.z()); }

// A size field given as a Python callable f(xyz: N x 3 array) -> N sizes, checked as size fields
// are (gmsh/size_field.h): every value finite and positive.
SizeFunction callable_size_field(py::object f, const std::string& name) {
  return [f, name](const std::vector<Vec3>& points, std::vector<double>& sizes) {
    const py::ssize_t n = static_cast<py::ssize_t>(points.size());
    py::array_t<double> xyz({n, static_cast<py::ssize_t>(3)});
    auto w = xyz.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i)
      for (py::ssize_t k = 0; k < 3; ++k) w(i, k) = points[static_cast<std::size_t>(i)][static_cast<int>(k)];
    py::object r = f(xyz);
    py::array_t<double, py::array::c_style | py::array::forcecast> values;
    try {
      values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
    } catch (const py::error_already_set&) {
      values = {};
    }
    if (!values || values.size() != n || (values.ndim() != 1 && !(values.ndim() == 2 && values.shape(1) == 1)))
      throw SpecError(fmt::format("the size field {} must return {} sizes (one per point) as a sequence of numbers, not {}", name,
                                  n, py::repr(r).cast<std::string>().substr(0, 80)));
    const double* v = values.data();
    sizes.assign(v, v + n);
    for (py::ssize_t i = 0; i < n; ++i) {
      const double s = sizes[static_cast<std::size_t>(i)];
      if (!std::isfinite(s) || !(s > 0))
        throw SpecError(fmt::format("the size field {} is {} at {}: a wanted size must be finite and positive", name,
                                    std::isnan(s) ? std::string("nan") : fmt::format("{}", s), point_text(points[static_cast<std::size_t>(i)])));
    }
  };
}

std::string callable_name(const py::object& f) {
  for (const char* a : {"__qualname__", "__name__"})
    if (py::hasattr(f, a)) return py::str(f.attr(a)).cast<std::string>();
  return py::repr(f).cast<std::string>();
}

// The keyword arguments of coarsen(), as one request.
struct CoarsenArguments {
  std::optional<std::string> region;
  std::optional<double> ratio;
  std::optional<long long> goal;
  py::object size_field = py::none();
  py::object geo = py::none(), log = py::none();
  double min_quality = 0.3;
  long long max_passes = 0;
  std::string method = "lasso";
  std::optional<long long> threads;
  std::optional<long long> tolerance;
  std::optional<double> trigger;
  long long max_valence = 5;
  std::string quality_ops = "auto";
  py::object chain = py::none();
};

ModelCoarsenRequest request_of(const CoarsenArguments& a) {
  ModelCoarsenRequest q;
  q.style = OptionStyle::keyword;
  CoarsenRequest& o = q.options;
  o.region = a.region.has_value();
  if (a.region) q.region = *a.region;
  o.size_field = !a.size_field.is_none();
  if (o.size_field) {
    if (py::isinstance<py::str>(a.size_field) || py::hasattr(a.size_field, "__fspath__")) {
      q.size_field = path_of(a.size_field, "size_field");
    } else if (PyCallable_Check(a.size_field.ptr())) {
      q.size_field = callable_name(a.size_field);
      q.size_function = callable_size_field(a.size_field, q.size_field);
    } else {
      throw InputError(fmt::format("size_field must be a spec (an expression, a .geo, .pos or .msh file) or a callable "
                                   "f(xyz) -> sizes, not {}",
                                   py::repr(py::type::handle_of(a.size_field)).cast<std::string>()),
                       ExitCode::usage);
    }
  }
  o.ratio = a.ratio;
  o.goal = a.goal;
  o.tolerance = a.tolerance;
  o.trigger = a.trigger;
  o.min_quality = a.min_quality;
  o.max_passes = a.max_passes;
  o.max_valence = a.max_valence;
  o.method = a.method;
  o.quality_ops = a.quality_ops;
  o.threads = a.threads;
  q.geo = path_of(a.geo, "geo");
  q.log = path_of(a.log, "log");
  q.chain = path_of(a.chain, "chain");
  q.progress = [](int, std::size_t, std::size_t) { check_signals(); };
  return q;
}

void warn_report(const nlohmann::json& report) {
  if (report.contains("warnings"))
    for (const auto& w : report["warnings"]) warn(w.get<std::string>());
}

// ------------------------------------------------------------------------------ the Gmsh model

py::dict coarsen_model(const CoarsenArguments& a) {
  const nlohmann::json report = coarsen_current_model(request_of(a));
  warn_report(report);
  return to_python(report);
}

py::dict restore_model(const py::object& log, std::optional<int> passes, std::optional<std::string> region,
                       const py::object& log_out, double min_quality) {
  const std::string path = path_of(log, "log");
  if (path.empty()) throw InputError("restore needs the log that coarsen(log=...) wrote", ExitCode::usage);
  if (region) {
    if (passes) throw InputError("passes undoes whole passes: give it or a region, not both", ExitCode::usage);
    return to_python(restore_current_model_region(path, *region, path_of(log_out, "log_out"), OptionStyle::keyword, min_quality));
  }
  if (!log_out.is_none()) throw InputError("log_out goes with region", ExitCode::usage);
  return to_python(restore_current_model(path, passes, OptionStyle::keyword));
}

// ------------------------------------------------------------------------------------- Mesh

//! A quad mesh held by Python: nodes, quads and line elements with their Gmsh tags, and what a
//! .msh file carries besides (entities, physical groups).
class Mesh {
 public:
  explicit Mesh(MshDocument doc) : doc_(std::move(doc)) {}

  static Mesh from_arrays(const py::array_t<double, py::array::c_style | py::array::forcecast>& nodes,
                          const py::array_t<long long, py::array::c_style | py::array::forcecast>& quads,
                          const py::object& node_tags, const py::object& quad_tags, const py::object& surfaces,
                          const py::object& lines, const py::object& line_tags, const py::object& curves);

  const MshDocument& document() const { return doc_; }

  py::array_t<double> nodes() const {
    const std::vector<Node> order = node_order();
    py::array_t<double> a({static_cast<py::ssize_t>(order.size()), static_cast<py::ssize_t>(3)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < order.size(); ++i) {
      const Vec3& p = doc_.mesh.position(order[i]);
      for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = p[k];
    }
    return a;
  }
  py::array_t<long long> node_tags() const {
    const std::vector<Node> order = node_order();
    std::vector<long long> t;
    for (Node v : order) t.push_back(static_cast<long long>(doc_.mesh.tag(v)));
    return py::array_t<long long>(static_cast<py::ssize_t>(t.size()), t.data());
  }
  py::array_t<long long> quads() const {
    const std::map<std::uint32_t, long long> index = node_index();
    const std::vector<Quad> order = quad_order();
    py::array_t<long long> a({static_cast<py::ssize_t>(order.size()), static_cast<py::ssize_t>(4)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < order.size(); ++i) {
      const auto c = doc_.mesh.file_corners(order[i]);
      for (int k = 0; k < 4; ++k) w(static_cast<py::ssize_t>(i), k) = index.at(c[static_cast<std::size_t>(k)].idx());
    }
    return a;
  }
  py::array_t<long long> quad_tags() const {
    std::vector<long long> t;
    for (Quad q : quad_order()) t.push_back(static_cast<long long>(doc_.mesh.tag(q)));
    return py::array_t<long long>(static_cast<py::ssize_t>(t.size()), t.data());
  }
  py::array_t<long long> surfaces() const {
    std::vector<long long> t;
    for (Quad q : quad_order()) t.push_back(doc_.mesh.surface(q));
    return py::array_t<long long>(static_cast<py::ssize_t>(t.size()), t.data());
  }
  py::array_t<long long> lines() const {
    const std::map<std::uint32_t, long long> index = node_index();
    const std::vector<Line> order = line_order();
    py::array_t<long long> a({static_cast<py::ssize_t>(order.size()), static_cast<py::ssize_t>(2)});
    auto w = a.mutable_unchecked<2>();
    for (std::size_t i = 0; i < order.size(); ++i) {
      const auto n = doc_.mesh.line_nodes(order[i]);
      for (int k = 0; k < 2; ++k) w(static_cast<py::ssize_t>(i), k) = index.at(n[static_cast<std::size_t>(k)].idx());
    }
    return a;
  }
  py::array_t<long long> line_tags() const {
    std::vector<long long> t;
    for (Line l : line_order()) t.push_back(static_cast<long long>(doc_.mesh.tag(l)));
    return py::array_t<long long>(static_cast<py::ssize_t>(t.size()), t.data());
  }
  py::array_t<long long> curves() const {
    std::vector<long long> t;
    for (Line l : line_order()) t.push_back(doc_.mesh.curve(l));
    return py::array_t<long long>(static_cast<py::ssize_t>(t.size()), t.data());
  }

  py::dict coarsen(const CoarsenArguments& a) {
    ModelCoarsenRequest q = request_of(a);
    const CheckedRequest checked = check_coarsen_request(q.options, q.style);
    std::optional<AtomicFile> log_file;
    if (!q.log.empty()) log_file.emplace(q.log);
    // Gmsh only for a .geo or a size-field spec: the caller's, when it has initialised Gmsh.
    std::optional<GmshSession> session;
    if (!q.geo.empty() || (checked.by_size && !q.size_function)) {
      if (GmshSession::initialized()) session.emplace(GmshSession::attach);
      else session.emplace();
    }
    MshDocument doc = doc_;  // the mesh changes only when the run succeeds
    const DocumentRunResult r = coarsen_document(session ? &*session : nullptr, doc, "the mesh", q, checked, false);
    if (log_file) {
      log_file->write(r.log_text);
      log_file->commit();
    }
    doc_ = std::move(doc);
    warn_report(r.report);
    return to_python(r.report);
  }

  py::dict restore(const py::object& log, std::optional<int> passes, std::optional<std::string> region,
                   const py::object& log_out, double min_quality) {
    const std::string path = path_of(log, "log");
    if (path.empty()) throw InputError("restore needs the log that coarsen(log=...) wrote", ExitCode::usage);
    const std::size_t quads_before = doc_.mesh.n_quads();
    if (region) {
      if (passes) throw InputError("passes undoes whole passes: give it or a region, not both", ExitCode::usage);
      const std::string rest = path_of(log_out, "log_out");
      if (rest.empty()) throw InputError("a region restore needs log_out: the log of what is left to restore", ExitCode::usage);
      AtomicFile rest_file(rest);
      const QLog l = read_log(path);
      RegionRestoreResult r = restore_document_region(doc_, l, *region, "the mesh", path, min_quality);
      rest_file.write(format_log(r.rest));
      rest_file.commit();
      r.document.source = "the mesh";
      doc_ = std::move(r.document);
      return to_python({{"groups", r.groups}, {"in_region", r.in_region}, {"undone", r.undone}, {"for_quality", r.for_quality},
                        {"quads_before", r.quads_before}, {"quads_after", r.quads_after}, {"log_out", rest}});
    }
    if (!log_out.is_none()) throw InputError("log_out goes with region", ExitCode::usage);
    check_restore_passes(passes, nullptr, doc_, "the mesh", path, OptionStyle::keyword);
    const QLog l = read_log(path);
    check_restore_passes(passes, &l, doc_, "the mesh", path, OptionStyle::keyword);
    const RestoreResult r = restore_text(doc_, l, passes, 4, "the mesh", path);
    for (const std::string& w : r.warnings) warn(w);
    doc_ = to_document(parse_msh(r.text, "the restored mesh"), "the mesh");
    return to_python({{"passes_before", r.from_state}, {"passes_after", r.to_state}, {"quads_before", quads_before},
                      {"quads_after", r.quads}, {"fingerprint", r.fingerprint}});
  }

  py::dict quality() const { return to_python(quality_json(summarize_quality(doc_.mesh))); }

  py::list check() const {
    const ValidityReport r = check_validity(doc_.mesh, doc_.build_problems);
    py::list out;
    if (r.ok()) return out;
    const std::string text = r.to_text();
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      if (end > start) out.append(py::str(text.substr(start, end - start)));
      start = end + 1;
    }
    return out;
  }

  void write(const py::object& path, const std::string& format) const {
    const std::string p = path_of(path, "path");
    int version = 0;
    if (format == "msh41" || format == "msh4" || format == "4.1") version = 4;
    else if (format == "msh22" || format == "msh2" || format == "2.2") version = 2;
    else throw InputError(fmt::format("unknown format '{}' (use msh41 or msh22)", format), ExitCode::usage);
    // Views of a file read whose mesh has changed are left out, each with a warning (as the
    // command prints it).
    std::vector<std::string> left_out;
    const MshFile f = to_msh(doc_, &left_out);
    for (const std::string& w : left_out) warn(w);
    write_file_atomically(p, format_msh(f, MshWriteOptions{version}));
  }

  std::string repr() const {
    return fmt::format("<quadlasso.Mesh: {} quads, {} nodes, {} line elements>", doc_.mesh.n_quads(), doc_.mesh.n_nodes(),
                       doc_.mesh.n_lines());
  }

 private:
  template <class H>
  std::vector<H> live_by_tag(std::size_t capacity) const {
    std::vector<H> out;
    for (std::size_t i = 0; i < capacity; ++i) {
      const H h(static_cast<std::uint32_t>(i));
      if (!doc_.mesh.is_deleted(h)) out.push_back(h);
    }
    std::sort(out.begin(), out.end(), [&](H a, H b) { return doc_.mesh.tag(a) < doc_.mesh.tag(b); });
    return out;
  }
  std::vector<Node> node_order() const { return live_by_tag<Node>(doc_.mesh.node_capacity()); }
  std::vector<Quad> quad_order() const { return live_by_tag<Quad>(doc_.mesh.quad_capacity()); }
  std::vector<Line> line_order() const { return live_by_tag<Line>(doc_.mesh.line_capacity()); }
  std::map<std::uint32_t, long long> node_index() const {
    std::map<std::uint32_t, long long> index;
    const std::vector<Node> order = node_order();
    for (std::size_t i = 0; i < order.size(); ++i) index[order[i].idx()] = static_cast<long long>(i);
    return index;
  }

  MshDocument doc_;
};

// Optional per-row integers: `n` values, or 1..n when None.
std::vector<long long> tags_or_default(const py::object& o, std::size_t n, const char* what, long long first = 1,
                                       bool constant = false) {
  std::vector<long long> out(n);
  if (o.is_none()) {
    for (std::size_t i = 0; i < n; ++i) out[i] = constant ? first : first + static_cast<long long>(i);
    return out;
  }
  const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.size()) != n)
    throw InputError(fmt::format("{} must hold {} integers, one per row", what, n), ExitCode::usage);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = a.data()[i];
    if (out[i] < 1) throw InputError(fmt::format("{}[{}] is {}: tags start at 1", what, i, out[i]), ExitCode::usage);
  }
  return out;
}

void refuse_repeats(const std::vector<long long>& tags, const char* what) {
  std::vector<long long> s = tags;
  std::sort(s.begin(), s.end());
  auto it = std::adjacent_find(s.begin(), s.end());
  if (it != s.end()) throw InputError(fmt::format("{} has tag {} twice", what, *it), ExitCode::usage);
}

Mesh Mesh::from_arrays(const py::array_t<double, py::array::c_style | py::array::forcecast>& nodes,
                       const py::array_t<long long, py::array::c_style | py::array::forcecast>& quads,
                       const py::object& node_tags, const py::object& quad_tags, const py::object& surfaces,
                       const py::object& lines, const py::object& line_tags, const py::object& curves) {
  if (nodes.ndim() != 2 || (nodes.shape(1) != 2 && nodes.shape(1) != 3))
    throw InputError("nodes must be an N x 3 (or N x 2) array of coordinates", ExitCode::usage);
  if (quads.ndim() != 2 || quads.shape(1) != 4)
    throw InputError("quads must be an M x 4 array of node indices (rows of nodes, from 0)", ExitCode::usage);
  const std::size_t n = static_cast<std::size_t>(nodes.shape(0)), m = static_cast<std::size_t>(quads.shape(0));
  const std::size_t dims = static_cast<std::size_t>(nodes.shape(1));
  const double* x = nodes.data();
  for (std::size_t i = 0; i < n * dims; ++i)
    if (!std::isfinite(x[i])) throw InputError(fmt::format("nodes[{}] has a coordinate that is not finite", i / dims), ExitCode::usage);
  const auto check_indices = [n](const long long* v, std::size_t count, std::size_t per, const char* what) {
    for (std::size_t i = 0; i < count * per; ++i)
      if (v[i] < 0 || static_cast<std::size_t>(v[i]) >= n)
        throw InputError(fmt::format("{}[{}] refers to node {}, but nodes has {} rows", what, i / per, v[i], n), ExitCode::usage);
  };
  check_indices(quads.data(), m, 4, "quads");
  std::optional<py::array_t<long long, py::array::c_style | py::array::forcecast>> line_array;
  std::size_t l = 0;
  if (!lines.is_none()) {
    line_array = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(lines);
    if (!*line_array || line_array->ndim() != 2 || line_array->shape(1) != 2)
      throw InputError("lines must be an L x 2 array of node indices (rows of nodes, from 0)", ExitCode::usage);
    l = static_cast<std::size_t>(line_array->shape(0));
    check_indices(line_array->data(), l, 2, "lines");
  } else if (!line_tags.is_none() || !curves.is_none()) {
    throw InputError("line_tags and curves go with lines", ExitCode::usage);
  }
  const std::vector<long long> nt = tags_or_default(node_tags, n, "node_tags");
  const std::vector<long long> qt = tags_or_default(quad_tags, m, "quad_tags");
  const std::vector<long long> qs = tags_or_default(surfaces, m, "surfaces", 1, true);
  // Line elements take the tags after the quads' unless given (element tags are shared).
  long long max_quad = 0;
  for (long long t : qt) max_quad = std::max(max_quad, t);
  const std::vector<long long> lt = tags_or_default(line_tags, l, "line_tags", max_quad + 1);
  const std::vector<long long> lc = tags_or_default(curves, l, "curves", 1, true);
  refuse_repeats(nt, "node_tags");
  std::vector<long long> et = qt;
  et.insert(et.end(), lt.begin(), lt.end());
  refuse_repeats(et, "quad_tags and line_tags");

  // As a msh 2.2 file: nodes without classification, which the document derives (core/classify.h):
  // boundary and line-element nodes on curves, corners on model points.
  std::string text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n";
  text += fmt::format("{}\n", n);
  for (std::size_t i = 0; i < n; ++i)
    text += fmt::format("{} {} {} {}\n", nt[i], x[i * dims], x[i * dims + 1], dims == 3 ? x[i * dims + 2] : 0.0);
  text += fmt::format("$EndNodes\n$Elements\n{}\n", m + l);
  for (std::size_t i = 0; i < l; ++i) {
    const long long* v = line_array->data() + 2 * i;
    text += fmt::format("{} 1 2 0 {} {} {}\n", lt[i], lc[i], nt[static_cast<std::size_t>(v[0])], nt[static_cast<std::size_t>(v[1])]);
  }
  const long long* q = quads.data();
  for (std::size_t i = 0; i < m; ++i) {
    const long long* c = q + 4 * i;
    text += fmt::format("{} 3 2 0 {} {} {} {} {}\n", qt[i], qs[i], nt[static_cast<std::size_t>(c[0])], nt[static_cast<std::size_t>(c[1])],
                        nt[static_cast<std::size_t>(c[2])], nt[static_cast<std::size_t>(c[3])]);
  }
  text += "$EndElements\n";
  MshDocument doc = to_document(parse_msh(text, "the mesh"), "the mesh");
  // A mesh made in memory has no file format of its own: it is written (and restored) as 4.1.
  doc.header.version_major = 4;
  doc.header.version_minor = 1;
  return Mesh(std::move(doc));
}

// ------------------------------------------------------------------------------------- module

// The keyword arguments of coarsen(), shared by the module function and Mesh.coarsen.
#define QUADLASSO_COARSEN_ARGS                                                                               \
  py::arg("region") = py::none(), py::arg("ratio") = py::none(), py::arg("goal") = py::none(),              \
      py::arg("size_field") = py::none(), py::arg("geo") = py::none(), py::arg("log") = py::none(),         \
      py::arg("min_quality") = 0.3, py::arg("max_passes") = 0, py::arg("method") = "lasso",                 \
      py::arg("threads") = py::none(), py::kw_only(), py::arg("tolerance") = py::none(),                    \
      py::arg("trigger") = py::none(), py::arg("max_valence") = 5, py::arg("quality_ops") = "auto",              \
      py::arg("chain") = py::none()

CoarsenArguments arguments(std::optional<std::string> region, std::optional<double> ratio, std::optional<long long> goal,
                           py::object size_field, py::object geo, py::object log, double min_quality, long long max_passes,
                           std::string method, std::optional<long long> threads, std::optional<long long> tolerance,
                           std::optional<double> trigger, long long max_valence, std::string quality_ops, py::object chain) {
  CoarsenArguments a;
  a.region = std::move(region);
  a.ratio = ratio;
  a.goal = goal;
  a.size_field = std::move(size_field);
  a.geo = std::move(geo);
  a.log = std::move(log);
  a.min_quality = min_quality;
  a.max_passes = max_passes;
  a.method = std::move(method);
  a.threads = threads;
  a.tolerance = tolerance;
  a.trigger = trigger;
  a.max_valence = max_valence;
  a.quality_ops = std::move(quality_ops);
  a.chain = std::move(chain);
  return a;
}

const char* const kCoarsenDoc = R"(Coarsen the mesh of Gmsh's current model in place.

The model's mesh (nodes, quads, line elements, point elements; entities, physical groups and
classification; parametric coordinates when present) is read through the Gmsh API, coarsened as
`quadlasso coarsen` does, and replaces the model's mesh: `gmsh.write()` afterwards writes the
coarsened mesh with its physical groups. On error nothing changes (the model's mesh, Gmsh's
models, views and options are as they were) and a quadlasso.Error says why, with the command's
one-line message.

region: a region spec ("box:x0,y0,x1,y1", "disk:cx,cy,r", "physical:NAME_OR_TAG", "surface:TAG",
    "elements:FILE", joined with "+"); with ratio (default 0.5) or goal.
size_field: instead of a region, the wanted element size: a Gmsh MathEval expression in x, y, z,
    a .geo file with a Background Field, a .pos/.msh view, or a callable f(xyz) -> sizes taking an
    N x 3 numpy array and returning N sizes.
geo: a .geo model whose exact curves boundary nodes slide on; by default the model's own
    geometry (a model opened from a .msh has only discrete curves: then the mesh's polylines).
log: write the .qlog that quadlasso.restore(log) undoes the run with.
chain: with log, the log the mesh already has (the rest log of a region restore): the new log
    continues it, so that one restore leads back to its original (the command's --chain).
min_quality, max_passes, method ("lasso" or "adaptive-chord"), tolerance, trigger, max_valence,
    quality_ops: as the command's options of the same names.
threads: threads for the projection, the selection and the pulls (default: every core); the result is the same for any number.

Returns the report as a dict: the keys of `quadlasso coarsen --report`.)";

}  // namespace

}  // namespace quadlasso::python

PYBIND11_MODULE(quadlasso, m) {
  using namespace quadlasso;
  using namespace quadlasso::python;
  m.doc() =
      "quadlasso: local coarsening of all-quad meshes inside Gmsh scripts.\n\n"
      "coarsen() and restore() act on Gmsh's current model in place (the Gmsh of Debian's python3-gmsh: the same "
      "libgmsh.so the module links, see gmsh_library()); Mesh holds a mesh as numpy arrays.";
  m.attr("__version__") = QUADLASSO_VERSION;
  register_exceptions(m);

  m.def(
      "coarsen",
      [](std::optional<std::string> region, std::optional<double> ratio, std::optional<long long> goal, py::object size_field,
         py::object geo, py::object log, double min_quality, long long max_passes, std::string method,
         std::optional<long long> threads, std::optional<long long> tolerance, std::optional<double> trigger,
         long long max_valence, std::string quality_ops, py::object chain) {
        return coarsen_model(arguments(std::move(region), ratio, goal, std::move(size_field), std::move(geo), std::move(log),
                                       min_quality, max_passes, std::move(method), threads, tolerance, trigger, max_valence,
                                       std::move(quality_ops), std::move(chain)));
      },
      kCoarsenDoc, QUADLASSO_COARSEN_ARGS);

  m.def("restore", &restore_model,
        "Undo the run that coarsen(log=...) recorded, on Gmsh's current model in place: all its passes, or the last "
        "`passes`. The model's mesh becomes the mesh before those passes exactly (node and element tags, coordinates "
        "bit for bit). Returns {passes_before, passes_after, quads_before, quads_after, fingerprint}.\n\n"
        "With region (a region spec, as coarsen's): undo only the edits whose footprint meets the region and every later "
        "edit depending on them, and write the log of what is left to log_out (required), which restores the rest of "
        "the way; min_quality bounds quads whose corners undone and kept edits both moved. Returns {groups, in_region, "
        "undone, for_quality, quads_before, quads_after, log_out}.",
        py::arg("log"), py::arg("passes") = py::none(), py::arg("region") = py::none(), py::kw_only(),
        py::arg("log_out") = py::none(), py::arg("min_quality") = 0.3);

  m.def("gmsh_library", &gmsh_library_path,
        "The file of the Gmsh shared library quadlasso's Gmsh calls go to. Python's gmsh module shares its state with "
        "quadlasso exactly when it loaded the same file (compare with os.path.realpath(gmsh.lib._name)).");

  py::class_<Mesh>(m, "Mesh",
                   "An all-quad mesh held as arrays, for scripts outside Gmsh (meshio users): nodes (N x 3), quads (M x "
                   "4 rows of node indices from 0), optional line elements (L x 2), with their Gmsh tags. Nodes on the "
                   "boundary (and on line elements) are put on curves, corners on model points, as for a msh 2.2 file.")
      .def(py::init(&Mesh::from_arrays), py::arg("nodes"), py::arg("quads"), py::kw_only(), py::arg("node_tags") = py::none(),
           py::arg("quad_tags") = py::none(), py::arg("surfaces") = py::none(), py::arg("lines") = py::none(),
           py::arg("line_tags") = py::none(), py::arg("curves") = py::none())
      .def_static(
          "read", [](const py::object& path) { return Mesh(read_document(path_of(path, "path"))); }, py::arg("path"),
          "Read a .msh file (4.1 or 2.2).")
      .def("write", &Mesh::write, py::arg("path"), py::arg("format") = "msh41",
           "Write the mesh as a .msh file (msh41 or msh22), atomically.")
      .def_property_readonly("nodes", &Mesh::nodes, "N x 3 coordinates, in node-tag order")
      .def_property_readonly("node_tags", &Mesh::node_tags, "the nodes' Gmsh tags")
      .def_property_readonly("quads", &Mesh::quads, "M x 4 rows of node indices (rows of nodes), in quad-tag order")
      .def_property_readonly("quad_tags", &Mesh::quad_tags, "the quads' Gmsh element tags")
      .def_property_readonly("surfaces", &Mesh::surfaces, "each quad's surface entity")
      .def_property_readonly("lines", &Mesh::lines, "L x 2 rows of node indices of the line elements")
      .def_property_readonly("line_tags", &Mesh::line_tags, "the line elements' Gmsh element tags")
      .def_property_readonly("curves", &Mesh::curves, "each line element's curve entity")
      .def(
          "coarsen",
          [](Mesh& self, std::optional<std::string> region, std::optional<double> ratio, std::optional<long long> goal,
             py::object size_field, py::object geo, py::object log, double min_quality, long long max_passes,
             std::string method, std::optional<long long> threads, std::optional<long long> tolerance,
             std::optional<double> trigger, long long max_valence, std::string quality_ops, py::object chain) {
            return self.coarsen(arguments(std::move(region), ratio, goal, std::move(size_field), std::move(geo), std::move(log),
                                          min_quality, max_passes, std::move(method), threads, tolerance, trigger,
                                          max_valence, std::move(quality_ops), std::move(chain)));
          },
          "Coarsen the mesh in place, with the arguments of quadlasso.coarsen() (geo is only used when given). A log "
          "written here belongs to the mesh as write() writes it in msh41, so `quadlasso restore` takes both.",
          QUADLASSO_COARSEN_ARGS)
      .def("restore", &Mesh::restore, py::arg("log"), py::arg("passes") = py::none(), py::arg("region") = py::none(),
           py::kw_only(), py::arg("log_out") = py::none(), py::arg("min_quality") = 0.3,
           "Undo the run (or its last `passes`, or with region and log_out the part in a region) a log recorded, in "
           "place, with the arguments of quadlasso.restore().")
      .def("quality", &Mesh::quality, "Quality statistics: the keys of `quadlasso quality --json`.")
      .def("check", &Mesh::check, "The problems that make the mesh invalid, one string each (empty when valid).")
      .def("__repr__", &Mesh::repr);
}
