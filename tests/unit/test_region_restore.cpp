// Restore by region and chained logs, on grids coarsened in code: a region restore brings back
// every original quad in the region (tags and coordinates) and leaves the far end exactly as
// coarsened; any set of groups undoes to a valid mesh whose rest log restores the original byte
// for byte; a run on a partly restored mesh continues the log, so one restore leads back to the
// start; the groups of a pass touch nothing in common.

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include <fmt/format.h>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/fields/transfer.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/history/region_restore.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

MshDocument reread(const std::string& text) { return to_document(parse_msh(text, "text"), "text"); }

MshDocument document_from(QuadMesh m) {
  MshDocument d;
  d.header.version_major = 4;
  d.header.version_minor = 1;
  d.mesh = std::move(m);
  return reread(format_document(d));
}

PassMark mark_of(const PassReport& p) {
  PassMark m;
  m.journal_mark = p.journal_mark;
  m.removed = p.removed;
  m.lassos = p.pulled;
  m.group_marks = p.group_marks;
  return m;
}

// One coarsening run through the command line's steps: the written file and its log.
struct CoarseRun {
  std::string written;
  QLog log;
};

CoarseRun coarsen_run(MshDocument& doc, const std::string& region, double ratio, int max_passes, const QLog* chain = nullptr) {
  Journal j(doc.mesh);
  std::optional<LogRecorder> rec;
  if (chain) rec.emplace(doc, j, *chain, "in.msh", "in.qlog");
  else rec.emplace(doc, j);
  CoarsenOptions opt;
  opt.ratio = ratio;
  opt.max_passes = max_passes;
  const QuadMesh before = doc.mesh;
  const FileOrder order = file_order(doc);
  const CoarsenReport rep = coarsen(j, parse_region(region, doc.mesh), opt);
  carry_views(before, order, doc);  // as the run layer does
  std::vector<PassMark> marks;
  for (const PassReport& p : rep.passes) marks.push_back(mark_of(p));
  CoarseRun r;
  r.written = format_document(doc);
  r.log = parse_log(format_log(rec->finish(doc, j, marks, r.written, 4)), "c.qlog");
  return r;
}

// A quad as a file has it: corner tags and corner coordinates, by quad tag.
struct FileQuad {
  std::array<std::size_t, 4> nodes;
  std::array<Vec3, 4> pos;
  Vec3 centroid;
  bool operator==(const FileQuad& o) const {
    if (nodes != o.nodes) return false;
    for (int k = 0; k < 4; ++k)
      if (pos[static_cast<std::size_t>(k)] != o.pos[static_cast<std::size_t>(k)]) return false;
    return true;
  }
};
std::map<std::size_t, FileQuad> quads_of(const QuadMesh& m) {
  std::map<std::size_t, FileQuad> out;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    FileQuad f;
    const auto c = m.file_corners(q);
    for (std::size_t k = 0; k < 4; ++k) {
      f.nodes[k] = m.tag(c[k]);
      f.pos[k] = m.position(c[k]);
    }
    f.centroid = m.centroid(q);
    out[m.tag(q)] = f;
  }
  return out;
}

QuadSelector selector(const std::string& spec) {
  return [spec](const Footprints& f) { return parse_region(spec, f.mesh).in; };
}

std::string full_restore(const RegionRestoreResult& r) {
  return restore_text(r.document, parse_log(format_log(r.rest), "rest.qlog"), std::nullopt, 0, "p.msh", "rest.qlog").text;
}

}  // namespace

TEST(RegionRestore, BringsBackTheRegionAndLeavesTheFarEndAsCoarsened) {
  // Two coarsened boxes of a 30 x 8 grid, far apart; the region restore takes the left one back.
  MshDocument doc = document_from(test::make_grid(30, 8).mesh);
  const std::string original = format_document(doc);
  const auto before = quads_of(doc.mesh);
  const CoarseRun run = coarsen_run(doc, "box:1,1,11,7+box:18,1,28,7", 0.4, 2);
  const MshDocument coarse = reread(run.written);
  const auto coarsened = quads_of(coarse.mesh);
  ASSERT_LT(coarsened.size(), before.size());

  const RegionRestoreResult r = restore_region(coarse, run.log, selector("box:0,0,13,8"));
  EXPECT_GT(r.in_region, 0u);
  EXPECT_LT(r.undone, r.groups) << "the far box was undone too";
  const auto restored = quads_of(r.document.mesh);
  // Every original quad left of x = 13: back, with its tag, corners and coordinates.
  std::size_t back = 0;
  for (const auto& [tag, q] : before) {
    if (q.centroid.x() > 13) continue;
    auto it = restored.find(tag);
    ASSERT_TRUE(it != restored.end()) << "quad " << tag << " did not come back";
    EXPECT_TRUE(it->second == q) << "quad " << tag << " came back changed";
    ++back;
  }
  EXPECT_GT(back, 80u);
  // The far end (right of x = 16): exactly as coarsened, and still coarsened.
  std::size_t far = 0, far_changed = 0;
  for (const auto& [tag, q] : coarsened) {
    bool right = true;
    for (const Vec3& p : q.pos) right = right && p.x() > 16;
    if (!right) continue;
    ++far;
    auto it = restored.find(tag);
    ASSERT_TRUE(it != restored.end()) << "far quad " << tag << " is gone";
    EXPECT_TRUE(it->second == q) << "far quad " << tag << " changed";
    far_changed += !(before.count(tag) && before.at(tag) == q);
  }
  EXPECT_GT(far, 0u);
  EXPECT_GT(far_changed, 0u) << "the far end should still be coarsened";
  // The rest log restores the original byte for byte, and the rest log's states are real ones.
  EXPECT_EQ(full_restore(r), original);
  EXPECT_EQ(r.rest.restores, run.log.restores);
  EXPECT_LT(group_count(r.rest), group_count(run.log));
}

TEST(RegionRestore, AnySetOfGroupsUndoesToAValidMeshAndTheRestLogFinishes) {
  MshDocument doc = document_from(test::make_grid(32, 12).mesh);
  const std::string original = format_document(doc);
  const CoarseRun run = coarsen_run(doc, "box:1,1,31,11", 0.6, 3);
  const MshDocument coarse = reread(run.written);
  ASSERT_GE(group_count(run.log), 4u);
  std::mt19937 rng(17);
  std::bernoulli_distribution pick(0.08);
  for (int trial = 0; trial < 12; ++trial) {
    SCOPED_TRACE(trial);
    std::vector<std::uint8_t> mask(coarse.mesh.quad_capacity(), 0);
    for (auto& f : mask) f = pick(rng);
    const RegionRestoreResult r = restore_region(coarse, run.log, mask);  // checks validity itself
    EXPECT_TRUE(check_validity(r.document.mesh, r.document.build_problems).ok());
    EXPECT_EQ(full_restore(r), original);
    EXPECT_EQ(r.undone == r.groups, r.rest.passes.empty());
    // A second region restore on the partly restored mesh, with the rest log.
    const RegionRestoreResult r2 = restore_region(r.document, r.rest, selector("box:0,0,8,12"));
    EXPECT_EQ(full_restore(r2), original);
  }
}

TEST(RegionRestore, NothingAndEverything) {
  MshDocument doc = document_from(test::make_grid(12, 8).mesh);
  const std::string original = format_document(doc);
  const CoarseRun run = coarsen_run(doc, "box:1,1,11,7", 0.5, 2);
  const MshDocument coarse = reread(run.written);
  const RegionRestoreResult none = restore_region(coarse, run.log, [](const Footprints&) { return std::vector<std::uint8_t>(); });
  EXPECT_EQ(none.undone, 0u);
  EXPECT_EQ(none.text, run.written);
  EXPECT_EQ(format_log(none.rest), format_log(run.log)) << "undoing nothing leaves the log as it was";
  const RegionRestoreResult all =
      restore_region(coarse, run.log, [](const Footprints& f) { return std::vector<std::uint8_t>(f.mesh.quad_capacity(), 1); });
  EXPECT_EQ(all.undone, all.groups);
  EXPECT_EQ(all.text, original);
  EXPECT_TRUE(all.rest.passes.empty());
  EXPECT_EQ(full_restore(all), original);
}

TEST(RegionRestore, GroupsOfAPassTouchNothingInCommonWithinTheirEditGroup) {
  // Two far-apart lassos pulled in one pass, then one smoothing over both: the log splits the
  // smoothing into its two independent parts, so each lasso restores alone.
  MshDocument doc = document_from(test::make_grid(30, 8).mesh);
  const CoarseRun run = coarsen_run(doc, "box:2,2,8,6+box:21,2,27,6", 0.3, 1);
  ASSERT_EQ(run.log.passes.size(), 1u);
  std::size_t smoothing_parts = 0;
  for (const LogGroup& g : run.log.passes[0].groups) smoothing_parts += g.quads.empty() && g.lines.empty();
  EXPECT_GE(smoothing_parts, 2u);
  const MshDocument coarse = reread(run.written);
  const RegionRestoreResult left = restore_region(coarse, run.log, selector("box:0,0,12,8"));
  const RegionRestoreResult right = restore_region(coarse, run.log, selector("box:18,0,30,8"));
  EXPECT_GT(left.undone, 0u);
  EXPECT_GT(right.undone, 0u);
  EXPECT_EQ(left.undone + right.undone, left.groups) << "the two sides share a group";
}

TEST(RegionRestore, ChainedRunsKeepOnePathBackToTheOriginal) {
  // A front moving right: restore ahead of it, coarsen behind it, four times; each run continues
  // the log of the mesh it starts from.
  MshDocument doc = document_from(test::make_grid(32, 8).mesh);
  const std::string original = format_document(doc);
  CoarseRun run = coarsen_run(doc, "box:9,1,31,7", 0.4, 2);
  std::size_t max_tag = 0;
  for (int step = 1; step <= 4; ++step) {
    SCOPED_TRACE(step);
    const double x = 4.0 + 6.0 * step;
    const MshDocument coarse = reread(run.written);
    const RegionRestoreResult r =
        restore_region(coarse, run.log, selector(fmt::format("box:{},0,{},8", x - 4, x + 4)));
    EXPECT_EQ(full_restore(r), original);
    MshDocument partly = r.document;
    max_tag = std::max(max_tag, partly.mesh.max_node_tag());
    for (const LogPass& p : r.rest.passes) max_tag = std::max(max_tag, p.node_tags_after);
    CoarseRun next = coarsen_run(partly, fmt::format("box:1,1,{},7", x - 4.5), 0.3, 1, &r.rest);
    // The chained log holds the rest log's passes, then the new run's; new tags lie above every
    // tag the chain used.
    ASSERT_GE(next.log.passes.size(), r.rest.passes.size());
    for (std::size_t p = 0; p < r.rest.passes.size(); ++p) EXPECT_EQ(next.log.passes[p].after, r.rest.passes[p].after);
    for (std::size_t p = r.rest.passes.size(); p < next.log.passes.size(); ++p)
      for (const LogGroup& g : next.log.passes[p].groups)
        for (const auto& c : g.nodes)
          if (!c.before) {
            EXPECT_GT(c.tag, max_tag);
          }
    EXPECT_EQ(next.log.restores, run.log.restores);
    // Restoring the chained log in full: the original, byte for byte.
    EXPECT_EQ(restore_text(reread(next.written), next.log, std::nullopt, 0, "c.msh", "c.qlog").text, original);
    run = std::move(next);
  }
}

TEST(RegionRestore, RefusesForeignMeshesAndVersionOneLogs) {
  MshDocument a = document_from(test::make_grid(12, 8).mesh);
  MshDocument b = document_from(test::make_grid(12, 9).mesh);
  const CoarseRun ra = coarsen_run(a, "box:1,1,11,7", 0.5, 1);
  const CoarseRun rb = coarsen_run(b, "box:1,1,11,8", 0.5, 1);
  try {
    restore_region(reread(rb.written), ra.log, selector("box:0,0,12,8"));
    ADD_FAILURE() << "restored another mesh";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("does not belong"), std::string::npos) << e.what();
  }
  QLog v1 = ra.log;
  v1.version = 1;
  try {
    restore_region(reread(ra.written), v1, selector("box:0,0,12,8"));
    ADD_FAILURE() << "a version 1 log restored by region";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("version 1"), std::string::npos) << e.what();
  }
  MshDocument again = reread(ra.written);
  Journal j(again.mesh);
  EXPECT_THROW(LogRecorder(again, j, v1, "c.msh", "c.qlog"), LogError);
  MshDocument other = reread(rb.written);
  Journal j2(other.mesh);
  EXPECT_THROW(LogRecorder(other, j2, ra.log, "b.msh", "a.qlog"), LogError);
}

TEST(RegionRestore, ALaterEditMovingAnotherCornerOfTheSameQuadIsUndoneWithIt) {
  // Group A moves node (1,1) left; group B then moves its neighbour (2,1) left past where (1,1)
  // was. They share no node, but the quad between them would be inverted with B kept and A
  // undone: B moves a corner of a quad whose corner A moved and would leave it inverted, so B
  // depends on A.
  test::Grid g = test::make_grid(4, 3);
  MshDocument doc = document_from(std::move(g.mesh));
  const std::string original = format_document(doc);
  auto node_at = [&](double x, double y) {
    for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      if (doc.mesh.position(v) == Vec3(x, y, 0)) return v;
    }
    return Node();
  };
  const Node a = node_at(1, 1), b = node_at(2, 1);
  ASSERT_TRUE(a.is_valid() && b.is_valid());
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  PassMark pm;
  pm.journal_mark = j.mark();
  {
    Transaction tx(j);
    j.move_node(a, Vec3(0.5, 1, 0));
    ASSERT_TRUE(tx.commit());
  }
  pm.group_marks = {pm.journal_mark, j.mark()};
  {
    Transaction tx(j);
    j.move_node(b, Vec3(0.8, 1, 0));
    ASSERT_TRUE(tx.commit());
  }
  const std::string written = format_document(doc);
  const QLog log = parse_log(format_log(rec.finish(doc, j, {pm}, written, 4)), "c.qlog");
  ASSERT_EQ(group_count(log), 2u);
  EXPECT_EQ(log.passes[0].groups[0].footprint.size(), 4u) << "the four quads around (1,1)";
  const RegionRestoreResult r = restore_region(reread(written), log, selector("box:0,0,0.9,0.9"));
  EXPECT_EQ(r.in_region, 1u);
  EXPECT_EQ(r.undone, 2u);
  EXPECT_EQ(r.for_quality, 1u) << "B is undone for the quad it would invert";
  EXPECT_EQ(r.text, original);
  // B alone may go: nothing later depends on it.
  const RegionRestoreResult rb = restore_region(reread(written), log, selector("box:2.1,0,4,3"));
  EXPECT_EQ(rb.undone, 1u);
  EXPECT_EQ(full_restore(rb), original);
}

TEST(RegionRestore, ViewsComeBackWithTheirOriginalValuesAlongAChain) {
  // A grid with node data u = x + 2y: coarsened, restored by region, coarsened again with the
  // log chained, then restored in full: the original file, views included, byte for byte; on the
  // way every node carries u to rounding.
  MshDocument doc = document_from(test::make_grid(24, 8).mesh);
  MshView u;
  u.kind = MshView::Kind::node_data;
  u.string_tags = {"u"};
  u.real_tags = {0.0};
  u.int_tags = {0, 1, 0};
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    u.tags.push_back(doc.mesh.tag(n));
    u.values.push_back(doc.mesh.position(n).x() + 2 * doc.mesh.position(n).y());
  }
  doc.views = {u};
  doc = reread(format_document(doc));
  ASSERT_EQ(doc.views.size(), 1u);
  const std::string original = format_document(doc);
  auto linear = [](const MshDocument& d) {
    ASSERT_EQ(d.views.size(), 1u);
    const MshView& v = d.views[0];
    ASSERT_EQ(v.tags.size(), d.mesh.n_nodes());
    std::map<std::size_t, double> at;
    for (std::size_t i = 0; i < v.tags.size(); ++i) at[v.tags[i]] = v.values[i];
    for (std::size_t i = 0; i < d.mesh.node_capacity(); ++i) {
      const Node n(static_cast<std::uint32_t>(i));
      if (d.mesh.is_deleted(n)) continue;
      EXPECT_NEAR(at.at(d.mesh.tag(n)), d.mesh.position(n).x() + 2 * d.mesh.position(n).y(), 1e-12);
    }
  };
  const CoarseRun first = coarsen_run(doc, "box:1,1,23,7", 0.4, 1);
  const MshDocument coarse = reread(first.written);
  linear(coarse);
  EXPECT_FALSE(first.log.views.empty());
  const RegionRestoreResult r = restore_region(coarse, first.log, selector("box:0,0,9,8"));
  linear(r.document);
  EXPECT_GT(r.values_given, 0u);
  MshDocument partly = r.document;
  const CoarseRun second = coarsen_run(partly, "box:1,1,8,7", 0.4, 1, &r.rest);
  const MshDocument again = reread(second.written);
  linear(again);
  const RestoreResult back = restore_text(again, parse_log(format_log(second.log), "c.qlog"), std::nullopt, 0, "c.msh", "c.qlog");
  EXPECT_EQ(back.text, original);
  EXPECT_GT(back.values_given, 0u);
}

TEST(RegionRestore, ViewRecordsRoundTripAndMalformedOnesAreRefused) {
  MshDocument doc = document_from(test::make_grid(10, 6).mesh);
  MshView e;
  e.kind = MshView::Kind::element_node_data;
  e.string_tags = {"edge values"};
  e.real_tags = {0.0};
  e.int_tags = {3, 2, 0};
  e.components = 2;
  for (std::size_t i = 0; i < doc.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    e.tags.push_back(doc.mesh.tag(q));
    e.nodes_per_element.push_back(4);
    for (int k = 0; k < 8; ++k) e.values.push_back(0.25 * k + static_cast<double>(i));
  }
  doc.views = {e};
  doc = reread(format_document(doc));
  const std::string original = format_document(doc);
  const CoarseRun run = coarsen_run(doc, "box:1,1,9,5", 0.5, 1);
  ASSERT_EQ(run.log.views.size(), 1u);
  EXPECT_EQ(run.log.views[0].name, "edge values");
  EXPECT_EQ(run.log.views[0].time_step, 3);
  EXPECT_FALSE(run.log.views[0].values.empty());
  const std::string text = format_log(run.log);
  EXPECT_EQ(format_log(parse_log(text, "x.qlog")), text);
  EXPECT_EQ(restore_text(reread(run.written), run.log, std::nullopt, 0, "c.msh", "x.qlog").text, original);
  // Edited and sealed again: each edit is named, on one line.
  const std::string body = text.substr(0, text.size() - 72);
  auto sealed = [](const std::string& b) { return b + "sha256 " + sha256_hex(b) + "\n"; };
  const std::size_t view = body.find("\nview ") + 1;
  const std::size_t first_v = body.find("\nV ", view) + 1;
  const std::size_t second_v = body.find("\nV ", first_v) + 1;
  const std::string line1 = body.substr(first_v, second_v - first_v);
  struct Edit {
    std::string text, needle;
  };
  std::vector<Edit> edits{
      {body.substr(0, view) + "view wedge" + body.substr(body.find(' ', view + 5)), "unknown view kind"},
      {body.substr(0, first_v) + body.substr(second_v, body.find('\n', second_v) + 1 - second_v) + line1 +
           body.substr(body.find('\n', second_v) + 1),
       "increasing tag order"},
      {body.substr(0, first_v) + line1.substr(0, line1.rfind(',')) + "\n" + body.substr(second_v), "do not fit"},
      {body.substr(0, first_v) + body.substr(second_v), "entry count"},
  };
  for (const Edit& ed : edits) {
    try {
      parse_log(sealed(ed.text), "x.qlog");
      ADD_FAILURE() << "accepted: " << ed.needle;
    } catch (const LogError& err) {
      EXPECT_NE(std::string(err.what()).find(ed.needle), std::string::npos) << err.what();
    }
  }
}
