#include "quadlasso/gmsh/gmsh_model.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/gmsh_geometry.h"

namespace quadlasso {

namespace {

const char* entity_word(int dim) { return dim == 0 ? "point" : dim == 1 ? "curve" : dim == 2 ? "surface" : "volume"; }

bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

// Adds the nodes and elements of `f` to the current model (its mesh cleared first).
void add_mesh(const MshFile& f, const std::map<std::pair<int, int>, std::vector<double>>& parametric) {
  gmsh::model::mesh::clear();
  static const std::vector<double> none;
  for (const MshNodeBlock& b : f.node_blocks) {
    auto it = parametric.find({b.dim, b.tag});
    gmsh::model::mesh::addNodes(b.dim, b.tag, b.tags, b.xyz, it == parametric.end() ? none : it->second);
  }
  for (const MshElementBlock& b : f.element_blocks) gmsh::model::mesh::addElementsByType(b.tag, b.type, b.tags, b.nodes);
}

// The parametric coordinates a file's node blocks carry (curve blocks written parametric).
std::map<std::pair<int, int>, std::vector<double>> file_parametric(const GmshModelMesh& m) {
  std::map<std::pair<int, int>, std::vector<double>> out;
  for (const MshNodeBlock& b : m.file.node_blocks) {
    auto it = m.parametric.find({b.dim, b.tag});
    if (it == m.parametric.end()) continue;
    std::vector<double>& p = out[{b.dim, b.tag}];
    for (std::size_t t : b.tags) {
      const auto& uv = it->second.nodes.at(t).second;
      p.insert(p.end(), uv.begin(), uv.begin() + b.dim);
    }
  }
  return out;
}

}  // namespace

std::string gmsh_model_name(const std::string& model) {
  return model.empty() ? std::string("the unnamed Gmsh model") : fmt::format("the Gmsh model '{}'", model);
}

GmshModelMesh read_gmsh_model() {
  GmshModelMesh out;
  MshFile& f = out.file;
  f.version_major = 4;
  f.version_minor = 1;
  std::size_t same_name = 0;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::getCurrent(out.model);
    std::vector<std::string> models;
    gmsh::model::list(models);
    same_name = static_cast<std::size_t>(std::count(models.begin(), models.end(), out.model));
    if (same_name > 1) return;
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    for (auto [dim, tag] : groups) {
      MshPhysicalName p;
      p.dim = dim;
      p.tag = tag;
      gmsh::model::getPhysicalName(dim, tag, p.name);
      if (!p.name.empty()) f.physical_names.push_back(p);
    }
    gmsh::vectorpair entities;
    gmsh::model::getEntities(entities);
    std::stable_sort(entities.begin(), entities.end(), [](auto a, auto b) { return a.first < b.first; });
    std::vector<std::size_t> tags;
    std::vector<double> xyz, uvw;
    for (auto [dim, tag] : entities) {
      MshEntity e;
      e.dim = dim;
      e.tag = tag;
      gmsh::model::getBoundingBox(dim, tag, e.box[0], e.box[1], e.box[2], e.box[3], e.box[4], e.box[5]);
      gmsh::model::getPhysicalGroupsForEntity(dim, tag, e.physicals);
      if (dim > 0) {
        gmsh::vectorpair bounding;
        gmsh::model::getBoundary({{dim, tag}}, bounding, false, true, false);
        for (auto [bd, bt] : bounding) e.bounding.push_back(bt);
        // A curve's end point is written negated, as Gmsh writes a .msh.
        if (dim == 1 && e.bounding.size() == 2) e.bounding[1] = -std::abs(e.bounding[1]);
      }
      f.entities.push_back(e);

      gmsh::model::mesh::getNodes(tags, xyz, uvw, dim, tag, false, true);
      if (!tags.empty()) {
        MshNodeBlock b;
        b.dim = dim;
        b.tag = tag;
        b.tags = tags;
        b.xyz = xyz;
        if (dim > 0 && dim < 3 && uvw.size() == static_cast<std::size_t>(dim) * tags.size()) {
          GmshModelMesh::Parametric& p = out.parametric[{dim, tag}];
          for (std::size_t i = 0; i < tags.size(); ++i) {
            std::array<double, 2> uv{0, 0};
            for (int k = 0; k < dim; ++k) uv[static_cast<std::size_t>(k)] = uvw[static_cast<std::size_t>(dim) * i + static_cast<std::size_t>(k)];
            p.nodes[tags[i]] = {{xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}, uv};
          }
          if (dim == 1) {
            b.parametric = true;
            b.uvw = uvw;
          }
        }
        f.node_blocks.push_back(std::move(b));
      }
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> element_tags, node_tags;
      gmsh::model::mesh::getElements(types, element_tags, node_tags, dim, tag);
      for (std::size_t k = 0; k < types.size(); ++k) {
        if (element_tags[k].empty()) continue;
        MshElementBlock b;
        b.dim = dim;
        b.tag = tag;
        b.type = types[k];
        b.tags = std::move(element_tags[k]);
        b.nodes = std::move(node_tags[k]);
        f.element_blocks.push_back(std::move(b));
      }
      if (dim == 1) {
        int master = tag;
        std::vector<std::size_t> a, b;
        std::vector<double> affine;
        gmsh::model::mesh::getPeriodicNodes(dim, tag, master, a, b, affine);
        if (master != tag && !a.empty()) out.periodic_curves.push_back(tag);
      }
    }
  });
  out.name = gmsh_model_name(out.model);
  // Gmsh finds models by name (setCurrent): the mesh must go back into this very model.
  if (same_name > 1)
    throw InputError(fmt::format("Gmsh has {} models named '{}': give the current one a name of its own "
                                 "(gmsh.model.add(NAME) names a new model)",
                                 same_name, out.model),
                     ExitCode::usage);
  if (!o.ok()) throw GmshError(fmt::format("cannot read the mesh of {}: {}", out.name, o.last_error()));
  return out;
}

MshDocument gmsh_model_document(const GmshModelMesh& mesh) { return to_document(mesh.file, mesh.name); }

void write_gmsh_model(const MshFile& mesh, const GmshModelMesh& before) {
  // Checks first: the entities, and every parametric coordinate the new mesh needs.
  std::set<std::pair<int, int>> present;
  std::map<std::pair<int, int>, std::vector<double>> parametric;
  std::string current;
  const GmshOutcome o = gmsh_logged([&] {
    gmsh::model::setCurrent(before.model);
    gmsh::model::getCurrent(current);
    gmsh::vectorpair entities;
    gmsh::model::getEntities(entities);
    present.insert(entities.begin(), entities.end());
    for (const MshNodeBlock& b : mesh.node_blocks) {
      // Curves: the document's parameters, or none (then the document and the model agree that
      // the curve has none, and the model reads back as the document).
      if (b.dim == 1) {
        if (b.parametric && b.uvw.size() == b.tags.size()) parametric[{b.dim, b.tag}] = b.uvw;
        continue;
      }
      auto it = before.parametric.find({b.dim, b.tag});
      if (it == before.parametric.end() || b.dim != 2) continue;
      const std::size_t dim = 2;
      std::vector<double>& p = parametric[{b.dim, b.tag}];
      p.assign(dim * b.tags.size(), 0.0);
      std::vector<std::size_t> ask;  // indices of nodes Gmsh must parametrize
      std::vector<double> ask_xyz, ask_uv;
      for (std::size_t i = 0; i < b.tags.size(); ++i) {
        auto was = it->second.nodes.find(b.tags[i]);
        if (was != it->second.nodes.end() && same_bits(was->second.first.data(), &b.xyz[3 * i], 3)) {
          for (std::size_t k = 0; k < dim; ++k) p[dim * i + k] = was->second.second[k];
          continue;
        }
        ask.push_back(i);
        ask_xyz.insert(ask_xyz.end(), {b.xyz[3 * i], b.xyz[3 * i + 1], b.xyz[3 * i + 2]});
      }
      if (ask.empty()) continue;
      gmsh::model::getParametrization(b.dim, b.tag, ask_xyz, ask_uv);
      if (ask_uv.size() != dim * ask.size()) {
        parametric.erase({b.dim, b.tag});  // Gmsh cannot: the nodes go without
        continue;
      }
      for (std::size_t j = 0; j < ask.size(); ++j)
        for (std::size_t k = 0; k < dim; ++k) p[dim * ask[j] + k] = ask_uv[dim * j + k];
    }
  });
  if (!o.ok()) throw GmshError(fmt::format("cannot prepare the mesh of {}: {}", before.name, o.last_error()));
  if (current != before.model) throw GmshError(fmt::format("{} is no longer open in Gmsh", before.name));
  for (const MshNodeBlock& b : mesh.node_blocks)
    if (!present.count({b.dim, b.tag}))
      throw InputError(fmt::format("the mesh has nodes on {} {}, which {} does not have", entity_word(b.dim), b.tag, before.name));
  for (const MshElementBlock& b : mesh.element_blocks)
    if (!present.count({b.dim, b.tag}))
      throw InputError(fmt::format("the mesh has elements on {} {}, which {} does not have", entity_word(b.dim), b.tag, before.name));

  const GmshOutcome w = gmsh_logged([&] { add_mesh(mesh, parametric); });
  if (w.ok()) return;
  // Put the mesh that was read back, as it was.
  const GmshOutcome back = gmsh_logged([&] { add_mesh(before.file, file_parametric(before)); });
  throw GmshError(fmt::format("Gmsh could not take the new mesh of {}: {}{}", before.name, w.last_error(),
                              back.ok() ? std::string(" (its mesh is as it was)") : " (and its mesh could not be put back: " + back.last_error() + ")"));
}

}  // namespace quadlasso
