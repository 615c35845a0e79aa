#pragma once
//! \file scratch.h
//! Sets and maps over dense indices (node, quad, half-edge indices) that are emptied in O(1).
//!
//! Each entry carries the epoch in which it was set; `clear()` starts a new epoch, which forgets
//! every entry at once. The arrays grow to the largest index seen and are kept, so a hot path that
//! runs many small batches (a journal transaction, a re-link, a projection) allocates nothing in
//! the steady state and never pays for the size of the whole mesh. One object per thread: they are
//! not synchronised.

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

class StampSet {
 public:
  //! Forgets every member.
  void clear() {
    if (++epoch_ == 0) {  // wrapped: old stamps could alias the new epoch
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      epoch_ = 1;
    }
  }
  //! Adds i; false when it was already a member.
  bool insert(std::uint32_t i) {
    if (i >= stamp_.size()) grow(stamp_, i);
    if (stamp_[i] == epoch_) return false;
    stamp_[i] = epoch_;
    return true;
  }
  bool contains(std::uint32_t i) const { return i < stamp_.size() && stamp_[i] == epoch_; }
  void erase(std::uint32_t i) {
    if (contains(i)) stamp_[i] = epoch_ - 1;
  }

 private:
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 1;
};

//! A map from dense indices to values of T, emptied in O(1) like StampSet.
template <class T>
class StampMap {
 public:
  void clear() {
    if (++epoch_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      epoch_ = 1;
    }
  }
  //! The value at i, or null.
  T* find(std::uint32_t i) { return contains(i) ? &value_[i] : nullptr; }
  const T* find(std::uint32_t i) const { return contains(i) ? &value_[i] : nullptr; }
  bool contains(std::uint32_t i) const { return i < stamp_.size() && stamp_[i] == epoch_; }
  //! The value at i, made `init` first if absent; `fresh` tells which.
  T& get(std::uint32_t i, const T& init, bool* fresh = nullptr) {
    if (i >= stamp_.size()) {
      grow(stamp_, i);
      value_.reserve(stamp_.size());
      value_.resize(stamp_.size());
    }
    const bool f = stamp_[i] != epoch_;
    if (f) {
      stamp_[i] = epoch_;
      value_[i] = init;
    }
    if (fresh) *fresh = f;
    return value_[i];
  }
  void set(std::uint32_t i, const T& v) { get(i, v) = v; }

 private:
  std::vector<std::uint32_t> stamp_;
  std::vector<T> value_;
  std::uint32_t epoch_ = 1;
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
