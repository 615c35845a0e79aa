#pragma once
//! \file scratch.h
//! Sets and maps over dense indices (node, quad, half-edge indices) that are emptied in time
//! proportional to what was put in them since they were last emptied.
//!
//! Membership is one bit per index, and the members since the last `clear()` are listed, so
//! that `clear()` forgets exactly those. The arrays grow to the largest index seen and are kept,
//! so a hot path that runs many small batches (a journal transaction, a re-link, a projection)
//! allocates nothing in the steady state and never pays for the size of the whole mesh. A set
//! costs an eighth of a byte per index of the mesh (a map adds its value per index), which
//! matters because every thread keeps its own (they are not synchronised) at a few dozen places:
//! with a 32-bit stamp per index instead, they held about a sixth of the heap at a frontal
//! plate's peak.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadlasso {

//! Makes room for index i: an eighth to spare, and at least half as much again as before (so a
//! set that grows index by index copies itself a few times only). The arrays follow a mesh's
//! indices, which a pass extends by a few as it makes nodes and quads: doubling kept up to twice
//! the mesh's size for each of them. `resize` alone would double the capacity too, so the size
//! is reserved first.
template <class V>
void grow(V& v, std::size_t i) {
  const std::size_t n = std::max(i + 1 + i / 8, v.size() + v.size() / 2);
  v.reserve(n);
  v.resize(n);
}

//! Membership bits over dense indices and the list of indices added since the last clear.
class StampSet {
 public:
  //! Forgets every member: as many steps as members were added since the last clear.
  void clear() {
    for (const std::uint32_t i : added_) bits_[i >> 6] &= ~bit(i);
    added_.clear();
  }
  bool contains(std::uint32_t i) const {
    const std::size_t w = i >> 6;
    return w < bits_.size() && (bits_[w] & bit(i)) != 0;
  }
  //! Adds i; false when it was already a member.
  bool insert(std::uint32_t i) {
    const std::size_t w = i >> 6;
    if (w >= bits_.size()) grow(bits_, w);
    if ((bits_[w] & bit(i)) != 0) return false;
    bits_[w] |= bit(i);
    if (added_.size() >= 4 * bits_.size() * 64) compact();
    added_.push_back(i);
    return true;
  }
  void erase(std::uint32_t i) {
    if (contains(i)) bits_[i >> 6] &= ~bit(i);  // still listed: clear() clears its bit again
  }

 private:
  static std::uint64_t bit(std::uint32_t i) { return std::uint64_t{1} << (i & 63); }
  // Erased and added again many times between clears, an index is listed as often: the list
  // is remade from the bits once it holds several entries per index.
  void compact() {
    added_.clear();
    for (std::size_t w = 0; w < bits_.size(); ++w)
      for (std::uint64_t b = bits_[w]; b != 0; b &= b - 1)
        added_.push_back(static_cast<std::uint32_t>(w * 64 + static_cast<std::size_t>(__builtin_ctzll(b))));
  }
  std::vector<std::uint64_t> bits_;
  std::vector<std::uint32_t> added_;
};

//! A map from dense indices to values of T, emptied like StampSet.
template <class T>
class StampMap {
 public:
  void clear() { bits_.clear(); }
  //! The value at i, or null.
  T* find(std::uint32_t i) { return contains(i) ? &value_[i] : nullptr; }
  const T* find(std::uint32_t i) const { return contains(i) ? &value_[i] : nullptr; }
  bool contains(std::uint32_t i) const { return bits_.contains(i); }
  //! The value at i, made `init` first if absent; `fresh` tells which.
  T& get(std::uint32_t i, const T& init, bool* fresh = nullptr) {
    if (i >= value_.size()) grow(value_, i);
    const bool f = bits_.insert(i);
    if (f) value_[i] = init;
    if (fresh) *fresh = f;
    return value_[i];
  }
  void set(std::uint32_t i, const T& v) { get(i, v) = v; }

 private:
  StampSet bits_;
  std::vector<T> value_;
};

//! Directed edges (a pair of node indices packed in 64 bits) to 32-bit values: open addressing,
//! sized for the batch at hand, emptied in O(1). For re-linking twins among a few quads.
class EdgeTable {
 public:
  //! Empties the table and makes room for `n` entries.
  void reset(std::size_t n) {
    std::size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    if (cap > keys_.size()) {
      keys_.assign(cap, 0);
      values_.assign(cap, 0);
      stamp_.assign(cap, 0u);
      epoch_ = 1;
      mask_ = cap - 1;
      return;
    }
    if (++epoch_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      epoch_ = 1;
    }
    mask_ = cap - 1;  // a small batch uses the front of a larger table: fewer cache lines
  }
  //! Adds the entry; false (and nothing changed) when the key is already there.
  bool insert(std::uint64_t key, std::uint32_t value) {
    for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
      if (stamp_[s] != epoch_) {
        stamp_[s] = epoch_;
        keys_[s] = key;
        values_[s] = value;
        return true;
      }
      if (keys_[s] == key) return false;
    }
  }
  //! The value of `key`, or null.
  const std::uint32_t* find(std::uint64_t key) const {
    for (std::size_t s = slot(key);; s = (s + 1) & mask_) {
      if (stamp_[s] != epoch_) return nullptr;
      if (keys_[s] == key) return &values_[s];
    }
  }

 private:
  std::size_t slot(std::uint64_t key) const {
    key ^= key >> 29;
    key *= 0xbf58476d1ce4e5b9ULL;
    key ^= key >> 32;
    return static_cast<std::size_t>(key) & mask_;
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> values_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 1;
  std::size_t mask_ = 0;
};

//! Scratch reused from call to call keeps its memory; one that a call grew past room for this
//! many entries is released at the end of that call instead (a lattice of small rings stitched across
//! half a 1M-quad square left the smoother's, the collapse's and the re-link's scratch kept for the
//! rest of the run and alive at once at its peak: 66 MB of it).
inline constexpr std::size_t kKeepScratchUpTo = std::size_t{1} << 16;

//! Working memory owned by an object that may be copied: a copy starts with empty scratch of its
//! own, so two copies used by two threads never share it.
template <class T>
struct Scratch {
  T value;
  Scratch() = default;
  Scratch(const Scratch&) : value() {}
  Scratch& operator=(const Scratch&) { return *this; }
  Scratch(Scratch&&) noexcept : value() {}
  Scratch& operator=(Scratch&&) noexcept { return *this; }
  T* operator->() { return &value; }
  T& operator*() { return value; }
};

}  // namespace quadlasso
