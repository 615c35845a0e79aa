// Coarsening and restoring the mesh of Gmsh's current model in place, from C++ (gmsh/model_run.h):
// what the Python module stands on, here with Gmsh initialised by the test as a program that
// meshes with the Gmsh API would. Also run under the sanitizers.

#include <gmsh.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/gmsh_model.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/model_run.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

// The mesh of the current model, entity by entity: node tags and coordinates, element tags and
// nodes by type.
struct ModelMesh {
  std::map<std::pair<int, int>, std::pair<std::vector<std::size_t>, std::vector<double>>> nodes;
  std::map<std::pair<int, int>, std::vector<std::vector<std::size_t>>> elements;
  bool operator==(const ModelMesh& o) const { return nodes == o.nodes && elements == o.elements; }
};

ModelMesh model_mesh() {
  ModelMesh m;
  gmsh::vectorpair entities;
  gmsh::model::getEntities(entities);
  for (auto [dim, tag] : entities) {
    std::vector<std::size_t> t;
    std::vector<double> x, u;
    gmsh::model::mesh::getNodes(t, x, u, dim, tag);
    m.nodes[{dim, tag}] = {t, x};
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> et, en;
    gmsh::model::mesh::getElements(types, et, en, dim, tag);
    for (std::size_t k = 0; k < types.size(); ++k) {
      m.elements[{dim, tag}].push_back(et[k]);
      m.elements[{dim, tag}].push_back(en[k]);
    }
  }
  return m;
}

class GmshModel : public ::testing::Test {
 protected:
  void SetUp() override {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFactor", 2);
    gmsh::open(model("plate-hole.geo"));
    gmsh::option::setNumber("General.NumThreads", 1);
    gmsh::option::setNumber("Mesh.Algorithm", 8);
    gmsh::option::setNumber("Mesh.CrossFieldClosestPoint", 0);
    gmsh::option::setNumber("Mesh.RecombineAll", 1);
    gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 3);
    gmsh::model::mesh::generate(2);
  }
  void TearDown() override { gmsh::finalize(); }
};

ModelCoarsenRequest region_request(const std::string& spec, const std::string& log = {}) {
  ModelCoarsenRequest q;
  q.options.region = true;
  q.region = spec;
  q.options.ratio = 0.5;
  q.log = log;
  return q;
}

}  // namespace

TEST_F(GmshModel, CoarsenInPlaceThenRestoreGivesTheMeshBackExactly) {
  const ModelMesh original = model_mesh();
  const std::string log = scratch_dir("GmshModel") + "/plate.qlog";
  const nlohmann::json report = coarsen_current_model(region_request("box:0.5,0.3,2.1,1.9", log));
  EXPECT_GT(report["removed"].get<std::size_t>(), 0u);
  EXPECT_EQ(report["input"], "the Gmsh model 'plate-hole'");
  EXPECT_EQ(report["geo"], "the Gmsh model 'plate-hole'");
  const ModelMesh coarse = model_mesh();
  EXPECT_FALSE(coarse == original);
  // The model holds the coarsened document: read back, it is valid and has the report's quads.
  {
    GmshSession s(GmshSession::attach);
    const MshDocument doc = gmsh_model_document(read_gmsh_model());
    EXPECT_EQ(doc.mesh.n_quads(), report["quads_after"].get<std::size_t>());
  }
  const nlohmann::json r = restore_current_model(log, std::nullopt);
  EXPECT_EQ(r["passes_after"], 0);
  EXPECT_TRUE(model_mesh() == original);
}

TEST_F(GmshModel, AFailedCallLeavesTheModelAndGmshAsTheyWere) {
  const ModelMesh original = model_mesh();
  std::vector<std::string> models_before, models_after;
  gmsh::model::list(models_before);
  EXPECT_THROW(coarsen_current_model(region_request("disk:100,100,1")), SpecError);
  ModelCoarsenRequest q = region_request("box:0.5,0.3,2.1,1.9");
  q.geo = model("plate-hole.geo");
  q.progress = [](int, std::size_t, std::size_t) { throw Error(ExitCode::interrupted, "stopped"); };
  EXPECT_THROW(coarsen_current_model(q), Error);
  q.progress = nullptr;
  q.size_function = [](const std::vector<Vec3>& p, std::vector<double>& s) { s.assign(p.size(), -1.0); };
  q.options.region = false;
  q.options.ratio.reset();
  q.options.size_field = true;
  q.size_field = "negative";
  try {
    coarsen_current_model(q);
    ADD_FAILURE() << "a negative size was taken";
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("must be finite and positive"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(model_mesh() == original);
  gmsh::model::list(models_after);
  EXPECT_EQ(models_after, models_before);
  std::string current;
  gmsh::model::getCurrent(current);
  EXPECT_EQ(current, "plate-hole");
  double terminal = -1;
  gmsh::option::getNumber("General.Terminal", terminal);
  EXPECT_EQ(terminal, 0);
}
