#include "quadlasso/ops/pull_chord.h"

#include <algorithm>

#include "quadlasso/ops/collapse.h"

namespace quadlasso {

void chord_pull_joins(const QuadMesh& m, const Chord& chord, std::vector<Quad>& remove,
                      std::vector<std::pair<Node, Node>>& joins) {
  remove.clear();
  joins.clear();
  for (HalfEdge h : chord.crossings) {
    remove.push_back(quad_of(h));
    joins.emplace_back(m.from(h), m.to(h));
  }
  if (!chord.circular && !chord.crossings.empty()) {
    const HalfEdge out = opposite_in_quad(chord.crossings.back());
    joins.emplace_back(m.from(out), m.to(out));
  }
}

bool is_chord_pull_ok(const QuadMesh& m, const Chord& chord, const Geometry* geometry, std::string* why) {
  std::vector<Quad> remove;
  std::vector<std::pair<Node, Node>> joins;
  chord_pull_joins(m, chord, remove, joins);
  return is_collapse_ok(m, remove, joins, geometry, why);
}

bool pull_chord(Journal& j, const Chord& chord, const Geometry* geometry, const CommitCheck& check, std::string* why) {
  std::vector<Quad> remove;
  std::vector<std::pair<Node, Node>> joins;
  chord_pull_joins(j.mesh(), chord, remove, joins);
  return collapse(j, remove, joins, geometry, check, why);
}

}  // namespace quadlasso
