// Hash map from an undirected edge {a, b} to an id: open addressing with linear probing, kept at
// most about 2/3 full (the paper's perfect hashing plays the same role: O(1) lookups).
// {a, b}, a < b, is first looked for in a block of slots owned by a, so the edges of nearby
// vertices share cache lines when the vertices are numbered along a space-filling curve; a key
// that finds its owner's block full goes on with double hashing over the whole table (plain
// linear probing into the next blocks piles up on vertices with many edges).
#pragma once

#include <cstdint>
#include <vector>

namespace optimaltin {

class EdgeMap {
 public:
  // `vertices`: the largest vertex id + 1; `per_vertex`: expected edges per vertex.
  explicit EdgeMap(std::size_t vertices, std::size_t per_vertex = 8) : vertices_(vertices) {
    std::size_t block = 1;
    while (block < per_vertex * 3 / 2) block <<= 1;
    rehash(block);
  }

  // The id stored for {a, b}, or -1.
  std::int32_t find(std::int32_t a, std::int32_t b) const {
    std::uint64_t key = pack(a, b);
    for (Probe p(*this, key);; p.next()) {
      if (keys_[p.slot] == key) return values_[p.slot];
      if (keys_[p.slot] == kEmpty) return -1;
    }
  }

  // Slots a lookup of {a, b} examines (a diagnostic: the probe sequences must stay short).
  std::size_t probes(std::int32_t a, std::int32_t b) const {
    std::uint64_t key = pack(a, b);
    std::size_t count = 1;
    for (Probe p(*this, key); keys_[p.slot] != key && keys_[p.slot] != kEmpty; p.next()) ++count;
    return count;
  }

  // Stores {a, b} -> id unless present; returns the id now stored.
  std::int32_t insert(std::int32_t a, std::int32_t b, std::int32_t id) {
    if (3 * (size_ + 1) > 2 * keys_.size()) rehash(block_ * 2);
    std::uint64_t key = pack(a, b);
    for (Probe p(*this, key);; p.next()) {
      if (keys_[p.slot] == key) return values_[p.slot];
      if (keys_[p.slot] == kEmpty) {
        keys_[p.slot] = key;
        values_[p.slot] = id;
        ++size_;
        return id;
      }
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  static std::uint64_t pack(std::int32_t a, std::int32_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  }
  // The probe sequence of a key: its owner's block, then double hashing.
  struct Probe {
    Probe(const EdgeMap& m, std::uint64_t key)
        : map(m), hash(key * 0x9E3779B97F4A7C15ull),
          base((static_cast<std::size_t>(key >> 32) * m.block_) & m.mask_),
          within(static_cast<std::size_t>(hash >> 40)),
          step(static_cast<std::size_t>(hash >> 17) | 1) {
      slot = base + (within & (m.block_ - 1));
    }
    void next() {
      ++i;
      slot = i < map.block_ ? base + ((within + i) & (map.block_ - 1))
                            : (slot + step) & map.mask_;
    }
    const EdgeMap& map;
    std::uint64_t hash;
    std::size_t base, within, step, i = 0, slot = 0;
  };
  void rehash(std::size_t block) {
    std::size_t capacity = 16;
    while (capacity < vertices_ * block) capacity <<= 1;
    block_ = block;
    std::vector<std::uint64_t> old_keys(capacity, kEmpty);
    std::vector<std::int32_t> old_values(capacity);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = capacity - 1;
    size_ = 0;
    for (std::size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) {
        Probe p(*this, old_keys[i]);
        while (keys_[p.slot] != kEmpty) p.next();
        keys_[p.slot] = old_keys[i];
        values_[p.slot] = old_values[i];
        ++size_;
      }
  }

  std::vector<std::uint64_t> keys_;
  std::vector<std::int32_t> values_;
  std::size_t vertices_, block_ = 1, mask_ = 0, size_ = 0;
};

}  // namespace optimaltin
