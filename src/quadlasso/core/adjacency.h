#pragma once
//! \file adjacency.h
//! A graph's neighbour lists in one array (compressed rows), for conflict graphs of candidates:
//! built in two sweeps over the edges, no list of its own per vertex.

#include <algorithm>
#include <cstddef>
#include <vector>

namespace quadlasso {

//! Neighbour lists in one array (compressed rows): adj[v] is v's sorted list, no duplicates.
class Adjacency {
 public:
  struct Row {
    const int* b;
    const int* e;
    const int* begin() const { return b; }
    const int* end() const { return e; }
    std::size_t size() const { return static_cast<std::size_t>(e - b); }
  };
  Row operator[](std::size_t v) const { return {to_.data() + start_[v], to_.data() + start_[v + 1]}; }
  //! For a graph of n vertices whose edges (a, b), a != b, each either way or both, are what
  //! `edges(f)` calls f(a, b) with (twice: once to count, once to place).
  template <class Edges>
  void build(std::size_t n, const Edges& edges) {
    start_.assign(n + 1, 0);
    edges([&](int a, int b) {
      ++start_[static_cast<std::size_t>(a) + 1];
      ++start_[static_cast<std::size_t>(b) + 1];
    });
    for (std::size_t v = 0; v < n; ++v) start_[v + 1] += start_[v];
    to_.resize(start_[n]);
    std::vector<std::size_t> at(start_.begin(), start_.end() - 1);
    edges([&](int a, int b) {
      to_[at[static_cast<std::size_t>(a)]++] = b;
      to_[at[static_cast<std::size_t>(b)]++] = a;
    });
    // Sort each row and drop repeats, closing the gaps.
    std::size_t out = 0;
    for (std::size_t v = 0; v < n; ++v) {
      const std::size_t b = start_[v], e = start_[v + 1];
      std::sort(to_.begin() + static_cast<std::ptrdiff_t>(b), to_.begin() + static_cast<std::ptrdiff_t>(e));
      start_[v] = out;
      for (std::size_t k = b; k < e; ++k)
        if (k == b || to_[k] != to_[k - 1]) to_[out++] = to_[k];
    }
    start_[n] = out;
    to_.resize(out);
    to_.shrink_to_fit();
  }

 private:
  std::vector<std::size_t> start_;
  std::vector<int> to_;
};

}  // namespace quadlasso
