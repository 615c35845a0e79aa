#include <gtest/gtest.h>

#include <algorithm>

#include "quadlasso/dual/chords.h"
#include "quadlasso/ops/face_open.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

std::vector<std::size_t> sorted_lengths(const ChordSet& s) {
  std::vector<std::size_t> l;
  for (const Chord& c : s.chords) l.push_back(c.length());
  std::sort(l.begin(), l.end());
  return l;
}

}  // namespace

TEST(Chords, StructuredGridHasNxPlusNyStraightChords) {
  auto g = test::make_grid(5, 3);
  const ChordSet s = extract_chords(g.mesh);
  EXPECT_EQ(s.chords.size(), 8u);
  EXPECT_EQ(s.straight(), 8u);
  EXPECT_EQ(s.circular(), 0u);
  EXPECT_EQ(s.self_crossing(), 0u);
  EXPECT_EQ(s.self_adjacent(), 0u);
  // 5 columns of 3 quads, 3 rows of 5.
  EXPECT_EQ(sorted_lengths(s), (std::vector<std::size_t>{3, 3, 3, 3, 3, 5, 5, 5}));
  // Every quad is crossed by exactly two chords, one per edge pair.
  for (std::size_t q = 0; q < g.mesh.quad_capacity(); ++q) {
    EXPECT_GE(s.chord_of[2 * q], 0);
    EXPECT_GE(s.chord_of[2 * q + 1], 0);
    EXPECT_NE(s.chord_of[2 * q], s.chord_of[2 * q + 1]);
  }
  // Straight chords start and end on the boundary.
  for (const Chord& c : s.chords) {
    EXPECT_TRUE(g.mesh.is_boundary(c.crossings.front()));
    EXPECT_TRUE(g.mesh.is_boundary(opposite_in_quad(c.crossings.back())));
  }
}

TEST(Chords, AnnulusHasRadialStraightAndRingCircularChords) {
  const QuadMesh m = test::make_annulus(12, 3);
  const ChordSet s = extract_chords(m);
  EXPECT_EQ(s.straight(), 12u);
  EXPECT_EQ(s.circular(), 3u);
  for (const Chord& c : s.chords) EXPECT_EQ(c.length(), c.circular ? 12u : 3u);
  EXPECT_EQ(s.self_crossing(), 0u);
}

TEST(Chords, FaceOpenJoinsTwoRingsIntoOneSelfCrossingChord) {
  QuadMesh m = test::make_annulus(8, 2);
  Journal j(m);
  // Node 8 is on the middle ring; split it along its two radial edges.
  const Node v(8);
  std::vector<HalfEdge> out;
  m.outgoing(v, out);
  ASSERT_EQ(out.size(), 4u);
  HalfEdge in_edge, out_edge;
  for (HalfEdge h : out) {
    const double r = m.position(m.to(h)).norm();
    if (r < 1.25) in_edge = h;
    if (r > 1.75) out_edge = h;
  }
  ASSERT_TRUE(in_edge.is_valid() && out_edge.is_valid());
  ASSERT_TRUE(open_face(j, in_edge, out_edge).is_valid());
  const ChordSet s = extract_chords(m);
  EXPECT_EQ(s.circular(), 1u);
  EXPECT_EQ(s.straight(), 8u);
  ASSERT_EQ(s.self_crossing(), 1u);
  const Chord* ring = nullptr;
  for (const Chord& c : s.chords)
    if (c.circular) ring = &c;
  ASSERT_NE(ring, nullptr);
  EXPECT_EQ(ring->length(), 18u);  // both rings of 8 and the new quad twice
  EXPECT_TRUE(ring->self_adjacent);  // its two rings run side by side
}
