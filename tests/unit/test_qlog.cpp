// The coarsening log: SHA-256 against the standard's vectors; logs of journaled edits on meshes
// built in code restore every earlier state bit for bit (through the log's own text, and from the
// coarsened file as read back); damaged, truncated, foreign and re-signed logs are refused with a
// LogError, never a crash.

#include <gtest/gtest.h>

#include <random>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/dual/chords.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/ops/doublet.h"
#include "quadlasso/ops/edge_swap.h"
#include "quadlasso/ops/face_close.h"
#include "quadlasso/ops/pull_chord.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

// A document as `read_document` gives it for the file a mesh built in code makes.
MshDocument document_from(QuadMesh m) {
  MshDocument d;
  d.header.version_major = 4;
  d.header.version_minor = 1;
  d.mesh = std::move(m);
  return to_document(parse_msh(format_document(d), "built"), "built");
}

PassMark mark_at(std::size_t journal_mark) {
  PassMark m;
  m.journal_mark = journal_mark;
  return m;
}

PassMark mark_of(const PassReport& p) {
  PassMark m;
  m.journal_mark = p.journal_mark;
  m.removed = p.removed;
  m.lassos = p.pulled;
  m.edge_swaps = p.edge_swaps;
  m.face_opens = p.face_opens;
  m.templates = p.templates;
  m.group_marks = p.group_marks;
  return m;
}

MshDocument reread(const std::string& text) { return to_document(parse_msh(text, "text"), "text"); }

std::vector<Quad> live_quads(const QuadMesh& m) {
  std::vector<Quad> q;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i)
    if (!m.is_deleted(Quad(static_cast<std::uint32_t>(i)))) q.push_back(Quad(static_cast<std::uint32_t>(i)));
  return q;
}

// One random journaled edit: chord pulls (which remove line elements on the boundary), doublets
// (new nodes and quads, new tags), face closes, edge swaps, node moves. Returns whether one applied.
bool random_edit(Journal& j, const Geometry& geo, std::mt19937& rng) {
  QuadMesh& m = j.mesh();
  const auto quads = live_quads(m);
  if (quads.size() < 4) return false;
  std::uniform_int_distribution<std::size_t> pick(0, quads.size() - 1);
  std::uniform_int_distribution<int> corner(0, 3), kind(0, 5);
  CommitCheck loose;
  loose.require_positive = false;
  const Quad q = quads[pick(rng)];
  const int k = corner(rng);
  switch (kind(rng)) {
    case 0: return pull_chord(j, walk_chord(m, q, k % 2), &geo, loose);
    case 1: return insert_doublet(j, q, k).is_valid();
    case 2: return close_face(j, q, k, &geo, loose);
    case 3: return swap_edge(j, HalfEdge(4 * q.idx() + static_cast<std::uint32_t>(k)), k % 2 ? Spin::clockwise : Spin::counter_clockwise, loose);
    default: {
      std::uniform_real_distribution<double> d(-0.05, 0.05);
      Transaction tx(j);
      for (int c = 0; c < 4; ++c) {
        const Node v = m.corner(q, c);
        if (m.classification(v).dim == GeomDim::surface) j.move_node(v, m.position(v) + Vec3(d(rng), d(rng), 0));
      }
      return tx.commit(loose);
    }
  }
}

// A run of `passes` passes of random edits: the log, the coarsened file, and the file each pass
// started from.
struct EditRun {
  QLog log;
  std::string written;
  std::vector<std::string> states;  // states[k]: the file after k passes
};

EditRun random_run(QuadMesh mesh, unsigned seed, int passes, int edits_per_pass = 3) {
  EditRun run;
  MshDocument doc = document_from(std::move(mesh));
  const PolylineGeometry geo(doc.mesh);
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  std::mt19937 rng(seed);
  std::vector<PassMark> marks;
  run.states.push_back(format_document(doc));
  for (int p = 0; p < passes; ++p) {
    PassMark pm;
    pm.journal_mark = j.mark();
    int done = 0;
    for (int attempt = 0; attempt < 200 && done < edits_per_pass; ++attempt) done += random_edit(j, geo, rng);
    pm.lassos = static_cast<std::size_t>(done);
    marks.push_back(pm);
    run.states.push_back(format_document(doc));
  }
  run.written = format_document(doc);
  run.log = rec.finish(doc, j, marks, run.written, 4);
  return run;
}

void expect_log_error(const std::string& text, const std::string& needle = "") {
  try {
    parse_log(text, "x.qlog");
    ADD_FAILURE() << "accepted a bad log";
  } catch (const LogError& e) {
    if (!needle.empty()) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

}  // namespace

TEST(Sha256, StandardVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Padding edge cases: 55, 56 and 64 bytes need one, two and two blocks.
  EXPECT_EQ(sha256_hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(sha256_hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(sha256_hex(std::string(64, 'a')), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(QLog, EveryPassRestoresExactlyFromTheFileAsRead) {
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const EditRun run = random_run(test::make_grid(7, 6).mesh, seed, 4);
    ASSERT_EQ(run.log.passes.size(), 4u);
    const QLog log = parse_log(format_log(run.log), "x.qlog");
    EXPECT_EQ(format_log(log), format_log(run.log)) << "format and parse disagree, seed " << seed;
    const MshDocument back = reread(run.written);
    for (int n = 1; n <= 4; ++n) {
      const RestoreResult r = restore_text(back, log, n, 0, "c.msh", "x.qlog");
      EXPECT_EQ(r.to_state, 4 - n);
      EXPECT_EQ(r.text, run.states[static_cast<std::size_t>(4 - n)]) << "seed " << seed << ", undoing " << n << " passes";
    }
    // The mesh after pass 2 (a shorter run's file) is recognised, and undoes from there.
    const RestoreResult r2 = restore_text(reread(run.states[2]), log, std::nullopt, 0, "c2.msh", "x.qlog");
    EXPECT_EQ(r2.from_state, 2);
    EXPECT_EQ(r2.text, run.states[0]);
    // In memory, as a document: the same as reading the original file.
    const MshDocument orig = restore(back, log);
    EXPECT_EQ(format_document(orig), run.states[0]);
    EXPECT_TRUE(test::snapshot(orig.mesh) == test::snapshot(reread(run.states[0]).mesh));
  }
}

TEST(QLog, RecordsTagsLinesAndNetChanges) {
  auto g = test::make_grid(6, 4);
  MshDocument doc = document_from(std::move(g.mesh));
  const std::size_t lines_before = doc.mesh.n_lines();
  const std::size_t hw_node = doc.mesh.max_node_tag(), hw_element = doc.mesh.max_element_tag();
  const PolylineGeometry geo(doc.mesh);
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  // Pass 1: a doublet (new node, new quads, new tags). Pass 2: a chord pull across the mesh
  // (quads, nodes and two boundary line elements go). Pass 3: a node moved and moved back.
  std::vector<PassMark> marks{mark_at(j.mark())};
  ASSERT_TRUE(insert_doublet(j, Quad(8), 1).is_valid());
  marks.push_back(mark_at(j.mark()));
  ASSERT_TRUE(pull_chord(j, walk_chord(doc.mesh, Quad(4), 1), &geo) || pull_chord(j, walk_chord(doc.mesh, Quad(4), 0), &geo));
  ASSERT_LT(doc.mesh.n_lines(), lines_before);
  marks.push_back(mark_at(j.mark()));
  Node inner;
  for (std::size_t i = 0; i < doc.mesh.node_capacity() && !inner.is_valid(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (!doc.mesh.is_deleted(v) && doc.mesh.classification(v).dim == GeomDim::surface) inner = v;
  }
  const Vec3 p = doc.mesh.position(inner);
  {
    Transaction tx(j);
    j.move_node(inner, p + Vec3(0.01, 0, 0));
    ASSERT_TRUE(tx.commit());
  }
  {
    Transaction tx(j);
    j.move_node(inner, p);
    ASSERT_TRUE(tx.commit());
  }
  const std::string written = format_document(doc);
  const QLog log = rec.finish(doc, j, marks, written, 4);
  ASSERT_EQ(log.passes.size(), 3u);
  const LogPass& p1 = log.passes[0];
  EXPECT_EQ(p1.node_tags_before, hw_node);
  EXPECT_EQ(p1.element_tags_before, hw_element);
  EXPECT_GT(p1.node_tags_after, hw_node);
  bool new_node = false;
  for (const LogGroup& lg : p1.groups)
    for (const auto& c : lg.nodes) new_node |= !c.before && c.after && c.tag > hw_node;
  EXPECT_TRUE(new_node);
  const LogPass& p2 = log.passes[1];
  std::size_t lines_gone = 0, quads_gone = 0;
  for (const LogGroup& lg : p2.groups) {
    for (const auto& c : lg.lines) lines_gone += c.before && !c.after;
    for (const auto& c : lg.quads) quads_gone += c.before && !c.after;
  }
  EXPECT_EQ(lines_gone, lines_before - doc.mesh.n_lines());
  EXPECT_GE(quads_gone, 4u);
  // A move and its reverse are no net change: the pass is empty, and before == after.
  EXPECT_TRUE(log.passes[2].groups.empty());
  EXPECT_EQ(log.passes[2].before, log.passes[2].after);
  const RestoreResult r = restore_text(reread(written), log, std::nullopt, 0, "c.msh", "x.qlog");
  EXPECT_EQ(r.fingerprint, log.restores);
}

TEST(QLog, CoarsenPassesOnAGrid) {
  auto g = test::make_grid(14, 14);
  MshDocument doc = document_from(std::move(g.mesh));
  const std::string original = format_document(doc);
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  Region region = parse_region("box:2,2,12,12", doc.mesh);
  CoarsenOptions opt;
  opt.ratio = 0.6;
  const CoarsenReport rep = coarsen(j, region, opt);
  ASSERT_GE(rep.passes.size(), 1u);
  std::vector<PassMark> marks;
  for (const PassReport& p : rep.passes) marks.push_back(mark_of(p));
  // Each pass's edit groups lie inside the pass, in journal order; a pass that removed quads has
  // at least one group per pulled lasso cluster.
  for (std::size_t p = 0; p < rep.passes.size(); ++p) {
    const PassReport& pr = rep.passes[p];
    const std::size_t end = p + 1 < rep.passes.size() ? rep.passes[p + 1].journal_mark : j.mark();
    if (pr.removed > 0) {
      EXPECT_FALSE(pr.group_marks.empty());
    }
    for (std::size_t k = 0; k < pr.group_marks.size(); ++k) {
      EXPECT_GE(pr.group_marks[k], pr.journal_mark);
      EXPECT_LT(pr.group_marks[k], end);
      if (k > 0) {
        EXPECT_GT(pr.group_marks[k], pr.group_marks[k - 1]);
      }
    }
  }
  const std::string written = format_document(doc);
  const QLog log = parse_log(format_log(rec.finish(doc, j, marks, written, 4)), "x.qlog");
  EXPECT_EQ(restore_text(reread(written), log, std::nullopt, 0, "c.msh", "x.qlog").text, original);
  std::size_t removed = 0;
  for (const LogPass& p : log.passes) removed += p.removed;
  EXPECT_EQ(removed, rep.removed);
}

TEST(QLog, ParametricCurvesComeBackWithTheirParameters) {
  // A file whose curves carry parameters; an edit that leaves one curve node without a parameter
  // makes the coarsened file write that whole curve without them. Restoring gives them all back.
  auto g = test::make_grid(4, 3);
  MshDocument d0;
  d0.header.version_major = 4;
  d0.header.version_minor = 1;
  for (std::size_t i = 0; i < g.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    NodeClass c = g.mesh.classification(v);
    if (c.dim == GeomDim::curve) {
      c.u = g.mesh.position(v).x() + 10 * g.mesh.position(v).y();
      g.mesh.raw_set_class(v, c);
    }
  }
  for (int c = 1; c <= 4; ++c) d0.parametric_entities.insert({1, c});
  d0.mesh = std::move(g.mesh);
  const std::string original = format_document(d0);
  ASSERT_NE(original.find("\n1 1 1 3\n"), std::string::npos) << "curve 1 should be written parametric:\n" << original;
  MshDocument doc = reread(original);
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  std::vector<PassMark> marks{mark_at(j.mark())};
  Node on_curve;
  for (std::size_t i = 0; i < doc.mesh.node_capacity() && !on_curve.is_valid(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (doc.mesh.classification(v).dim == GeomDim::curve && doc.mesh.classification(v).entity == 1) on_curve = v;
  }
  ASSERT_TRUE(on_curve.is_valid());
  {
    Transaction tx(j);
    NodeClass c = doc.mesh.classification(on_curve);
    c.u = std::numeric_limits<double>::quiet_NaN();
    j.set_class(on_curve, c);
    j.move_node(on_curve, doc.mesh.position(on_curve) + Vec3(0.1, 0, 0));
    ASSERT_TRUE(tx.commit());
  }
  const std::string written = format_document(doc);
  ASSERT_EQ(written.find("\n1 1 1 3\n"), std::string::npos) << "curve 1 should have lost its parameters";
  const QLog log = parse_log(format_log(rec.finish(doc, j, marks, written, 4)), "x.qlog");
  ASSERT_EQ(log.passes[0].groups.size(), 1u) << "a curve's parameters come and go together: one group";
  EXPECT_GT(log.passes[0].groups[0].nodes.size(), 1u) << "every node of curve 1 changes in the file";
  EXPECT_EQ(restore_text(reread(written), log, std::nullopt, 0, "c.msh", "x.qlog").text, original);
}

TEST(QLog, ForeignMeshesAndStatesAreRefused) {
  const EditRun a = random_run(test::make_grid(7, 6).mesh, 3, 2);
  const EditRun b = random_run(test::make_grid(7, 6).mesh, 4, 2);
  const MshDocument b_coarse = reread(b.written);
  try {
    restore_text(b_coarse, a.log, std::nullopt, 0, "b.msh", "a.qlog");
    ADD_FAILURE() << "a log restored another mesh";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("does not belong to b.msh"), std::string::npos) << e.what();
  }
  try {
    restore_text(reread(a.states[0]), a.log, std::nullopt, 0, "a0.msh", "a.qlog");
    ADD_FAILURE() << "restored the original";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("already the mesh"), std::string::npos) << e.what();
  }
  try {
    restore_text(reread(a.written), a.log, 3, 0, "a.msh", "a.qlog");
    ADD_FAILURE() << "undid more passes than the log has";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::usage);
  }
}

TEST(QLog, TruncationsAndByteFlipsAreRefused) {
  const EditRun run = random_run(test::make_grid(5, 4).mesh, 7, 2, 2);
  const std::string text = format_log(run.log);
  ASSERT_NO_THROW(parse_log(text, "x.qlog"));
  expect_log_error("", "empty");
  expect_log_error("hello\n", "not a quadlasso coarsening log");
  // Every proper prefix.
  for (std::size_t n = 1; n < text.size(); ++n) expect_log_error(text.substr(0, n));
  expect_log_error(text.substr(0, text.size() - 1), "truncated");
  expect_log_error(text.substr(0, text.size() / 2), "truncated");
  // Every byte, one bit at a time (cycling through the bits).
  for (std::size_t i = 0; i < text.size(); ++i) {
    std::string t = text;
    t[i] = static_cast<char>(t[i] ^ (1 << (i % 8)));
    expect_log_error(t);
  }
  // Upper-case checksum digits are a one-bit flip too.
  std::string upper = text;
  for (std::size_t i = upper.size() - 65; i + 1 < upper.size(); ++i)
    if (upper[i] >= 'a' && upper[i] <= 'f') {
      upper[i] = static_cast<char>(upper[i] - 32);
      break;
    }
  expect_log_error(upper);
  std::string body = text;
  body[body.find("undoes ") + 7] ^= 1;
  expect_log_error(body, "corrupt");
}

TEST(QLog, ResignedTamperingIsRefusedWithoutACrash) {
  // A log edited and given a fresh checksum: the parser checks every field, restoring checks
  // every entry against the mesh and the result against the recorded fingerprint.
  const EditRun run = random_run(test::make_grid(6, 5).mesh, 11, 3);
  const std::string text = format_log(run.log);
  const std::string body = text.substr(0, text.size() - 72);
  const MshDocument back = reread(run.written);
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> at(0, body.size() - 1);
  const std::string alphabet = "0123456789abcdef-,= \nNQLx";
  std::uniform_int_distribution<std::size_t> ch(0, alphabet.size() - 1);
  int refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string t = body;
    t[at(rng)] = alphabet[ch(rng)];
    if (t == body) continue;
    const std::string signed_text = t + "sha256 " + sha256_hex(t) + "\n";
    try {
      const QLog log = parse_log(signed_text, "x.qlog");
      const RestoreResult r = restore_text(back, log, std::nullopt, 0, "c.msh", "x.qlog");
      // A change the restore did not need (a fingerprint of another state, a count of operations)
      // may pass; the result is then still the original.
      EXPECT_EQ(r.text, run.states[0]);
    } catch (const LogError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    } catch (const InputError& e) {
      ++refused;
      EXPECT_EQ(e.code(), ExitCode::usage);  // the number of passes changed
    }
  }
  EXPECT_GT(refused, 300);
}

TEST(QLog, FormatOfAFrameRoundTrips) {
  // Names with spaces, percent signs and non-ASCII bytes, physical tags, a periodic section
  // (with and without an affine map).
  auto g = test::make_grid(2, 2);
  MshDocument d0;
  d0.header.version_major = 4;
  d0.header.version_minor = 1;
  d0.header.physical_names.push_back({2, 7, "my plate 100% \xc3\xa9"});
  d0.header.physical_names.push_back({1, 3, ""});
  d0.header.periodic = {{1, 2, 4, {1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, {3, 1, 6, 4, 9, 7}},
                        {0, 2, 1, {}, {3, 1}}};
  d0.mesh = std::move(g.mesh);
  MshDocument doc = reread(format_document(d0));
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  const std::string written = format_document(doc, 2);
  const QLog log = rec.finish(doc, j, {}, written, 2);
  const QLog back = parse_log(format_log(log), "x.qlog");
  ASSERT_EQ(back.frame.header.physical_names.size(), 2u);
  EXPECT_EQ(back.frame.header.physical_names[0].name, "my plate 100% \xc3\xa9");
  EXPECT_EQ(back.frame.header.physical_names[1].name, "");
  ASSERT_EQ(back.frame.header.periodic.size(), 2u);
  EXPECT_EQ(back.frame.header.periodic[0].affine, d0.header.periodic[0].affine);
  EXPECT_EQ(back.frame.header.periodic[0].nodes, d0.header.periodic[0].nodes);
  EXPECT_TRUE(back.frame.header.periodic[1].affine.empty());
  EXPECT_EQ(back.frame.header.periodic[1].dim, 0);
  EXPECT_EQ(back.output_format, 2);
  EXPECT_EQ(format_log(back), format_log(log));
}

namespace {

// A 2 x 2 grid as read from a file, and the log of a run that changed nothing on it.
MshDocument small_grid() {
  auto g = test::make_grid(2, 2);
  MshDocument d0;
  d0.mesh = std::move(g.mesh);
  return reread(format_document(d0));
}
std::string no_op_log(MshDocument& doc) {
  Journal j(doc.mesh);
  const LogRecorder rec(doc, j);
  return format_log(rec.finish(doc, j, {}, format_document(doc), 4));
}
std::string resealed(std::string text) {
  text = text.substr(0, text.rfind("sha256 "));
  return text + "sha256 " + sha256_hex(text) + "\n";
}

// That log with its first line that starts with `line_start` written twice, its checksum made right.
std::string log_with_a_frame_line_twice(const std::string& line_start) {
  MshDocument doc = small_grid();
  std::string text = no_op_log(doc);
  const std::size_t at = text.find("\n" + line_start);
  if (at == std::string::npos) return "";
  const std::size_t end = text.find('\n', at + 1);
  text.insert(end, text.substr(at, end - at));  // the line again, right after it
  return resealed(text);
}

}  // namespace

// A frame that lists an entity twice would restore a file no reader accepts (found by fuzz_qlog).
TEST(QLog, AFrameListingAnEntityTwiceIsRefused) {
  const std::string text = log_with_a_frame_line_twice("entity 1 2 ");
  ASSERT_FALSE(text.empty());
  expect_log_error(text, "entity of dimension 1 with tag 2 is listed twice");
}

// So would one that lists an element block twice: the restore wrote its elements twice, every tag
// in it used twice (found by fuzz_qlog on a log of a run that changed nothing).
TEST(QLog, AFrameListingAnElementBlockTwiceIsRefused) {
  const std::string text = log_with_a_frame_line_twice("block ");
  ASSERT_FALSE(text.empty());
  expect_log_error(text, "is listed twice");
  expect_log_error(text, "element block");
}

// A log of a run that changed nothing gives back the mesh it undoes only if that is the mesh it
// says it restores (the restore used to hand back its `restores` fingerprint unchecked).
TEST(QLog, ALogOfARunThatChangedNothingMustRestoreTheMeshOfItsFingerprints) {
  MshDocument doc = small_grid();
  const std::string text = no_op_log(doc);
  const RestoreResult same = restore_text(doc, parse_log(text, "x.qlog"), std::nullopt, 0, "c.msh", "x.qlog");
  EXPECT_EQ(same.text, format_document(doc));
  const std::size_t at = text.find("\nrestores ");
  ASSERT_NE(at, std::string::npos);
  std::string other = text;
  char& digit = other[at + 10];
  digit = digit == '0' ? '1' : '0';
  const QLog log = parse_log(resealed(other), "x.qlog");
  try {
    restore_text(doc, log, std::nullopt, 0, "c.msh", "x.qlog");
    ADD_FAILURE() << "restored a mesh other than the one the log says it restores";
  } catch (const LogError& e) {
    EXPECT_NE(std::string(e.what()).find("does not restore c.msh exactly"), std::string::npos) << e.what();
  }
}
