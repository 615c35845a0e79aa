#pragma once
//! \file handles.h
//! Typed index handles for nodes, quads, half-edges and line elements.
//!
//! A handle is a 32-bit index into the arrays of a QuadMesh, with an invalid sentinel.
//! Distinct types keep a node index from being passed where a quad is expected; they print
//! as `n12`, `q12`, `h12`, `l12`.

#include <cstdint>
#include <functional>
#include <limits>
#include <ostream>

namespace quadlasso {

template <class Derived>
class BaseHandle {
 public:
  using index_type = std::uint32_t;
  static constexpr index_type invalid_index = std::numeric_limits<index_type>::max();

  constexpr BaseHandle() = default;
  constexpr explicit BaseHandle(index_type idx) : idx_(idx) {}

  //! The array index this handle refers to.
  constexpr index_type idx() const { return idx_; }
  constexpr bool is_valid() const { return idx_ != invalid_index; }
  constexpr explicit operator bool() const { return is_valid(); }

  friend constexpr bool operator==(Derived a, Derived b) { return a.idx_ == b.idx_; }
  friend constexpr bool operator!=(Derived a, Derived b) { return a.idx_ != b.idx_; }
  friend constexpr bool operator<(Derived a, Derived b) { return a.idx_ < b.idx_; }

 private:
  index_type idx_ = invalid_index;
};

struct Node : BaseHandle<Node> {
  using BaseHandle::BaseHandle;
};
struct Quad : BaseHandle<Quad> {
  using BaseHandle::BaseHandle;
};
//! Half-edge `4q+i` of quad `q` runs from corner `i` to corner `(i+1)%4`.
struct HalfEdge : BaseHandle<HalfEdge> {
  using BaseHandle::BaseHandle;
};
//! A line element (a boundary or interface edge stored as a Gmsh line).
struct Line : BaseHandle<Line> {
  using BaseHandle::BaseHandle;
};

inline std::ostream& operator<<(std::ostream& os, Node h) {
  return h.is_valid() ? os << 'n' << h.idx() : os << "n-";
}
inline std::ostream& operator<<(std::ostream& os, Quad h) {
  return h.is_valid() ? os << 'q' << h.idx() : os << "q-";
}
inline std::ostream& operator<<(std::ostream& os, HalfEdge h) {
  return h.is_valid() ? os << 'h' << h.idx() : os << "h-";
}
inline std::ostream& operator<<(std::ostream& os, Line h) {
  return h.is_valid() ? os << 'l' << h.idx() : os << "l-";
}

// Corner-table arithmetic: these need no mesh.

//! The quad a half-edge belongs to.
constexpr Quad quad_of(HalfEdge h) { return Quad(h.idx() / 4); }
//! The corner index (0..3) a half-edge starts from.
constexpr int corner_of(HalfEdge h) { return static_cast<int>(h.idx() % 4); }
//! Half-edge `i` (0..3) of quad `q`.
constexpr HalfEdge half_edge(Quad q, int i) { return HalfEdge(q.idx() * 4 + static_cast<std::uint32_t>(i)); }
//! The next half-edge in the same quad (counter-clockwise).
constexpr HalfEdge next(HalfEdge h) { return HalfEdge((h.idx() & ~3u) | ((h.idx() + 1) & 3u)); }
//! The previous half-edge in the same quad.
constexpr HalfEdge prev(HalfEdge h) { return HalfEdge((h.idx() & ~3u) | ((h.idx() + 3) & 3u)); }
//! The half-edge across the quad: this is how a chord walks (DESIGN: opposite_in_quad).
constexpr HalfEdge opposite_in_quad(HalfEdge h) { return HalfEdge((h.idx() & ~3u) | ((h.idx() + 2) & 3u)); }

}  // namespace quadlasso

namespace std {
template <>
struct hash<quadlasso::Node> {
  size_t operator()(quadlasso::Node h) const noexcept { return h.idx(); }
};
template <>
struct hash<quadlasso::Quad> {
  size_t operator()(quadlasso::Quad h) const noexcept { return h.idx(); }
};
template <>
struct hash<quadlasso::HalfEdge> {
  size_t operator()(quadlasso::HalfEdge h) const noexcept { return h.idx(); }
};
template <>
struct hash<quadlasso::Line> {
  size_t operator()(quadlasso::Line h) const noexcept { return h.idx(); }
};
}  // namespace std
