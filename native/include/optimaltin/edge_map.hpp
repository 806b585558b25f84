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

  // Adding new keys from several threads at once, in steps with nothing else in between:
  // reserve(size() + m) for the m claims to come (one thread); claim() each key on any thread,
  // with a position (a key may be claimed more than once); then first_position(slot) is the
  // smallest position claimed for the slot's key; set() stores each new key's id, add_size()
  // counts them (one thread). A claimed key must not be in the map before: its id would be
  // lowered to the position.
  void reserve(std::size_t total) {
    std::size_t block = block_;
    while (3 * total > 2 * capacity_for(block)) block *= 2;
    if (block != block_) rehash(block);
  }
  // Thread-safe against other claims only. Returns the key's slot.
  std::size_t claim(std::int32_t a, std::int32_t b, std::int32_t position) {
    std::uint64_t key = pack(a, b);
    for (Probe p(*this, key);; p.next()) {
      std::uint64_t seen = __atomic_load_n(&keys_[p.slot], __ATOMIC_RELAXED);
      if (seen == kEmpty &&
          __atomic_compare_exchange_n(&keys_[p.slot], &seen, key, false, __ATOMIC_RELAXED,
                                      __ATOMIC_RELAXED))
        seen = key;
      if (seen != key) continue;
      std::int32_t* v = &values_[p.slot];
      std::int32_t now = __atomic_load_n(v, __ATOMIC_RELAXED);
      while (position < now && !__atomic_compare_exchange_n(v, &now, position, true,
                                                            __ATOMIC_RELAXED, __ATOMIC_RELAXED)) {
      }
      return p.slot;
    }
  }
  std::int32_t first_position(std::size_t slot) const { return values_[slot]; }
  void set(std::size_t slot, std::int32_t id) { values_[slot] = id; }
  void add_size(std::size_t count) { size_ += count; }
  std::size_t size() const { return size_; }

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
  // The value of an empty slot (so that a claim's smallest position starts from it).
  static constexpr std::int32_t kUnset = 0x7fffffff;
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
  std::size_t capacity_for(std::size_t block) const {
    std::size_t capacity = 16;
    while (capacity < vertices_ * block) capacity <<= 1;
    return capacity;
  }
  void rehash(std::size_t block) {
    std::size_t capacity = capacity_for(block);
    block_ = block;
    std::vector<std::uint64_t> old_keys(capacity, kEmpty);
    std::vector<std::int32_t> old_values(capacity, kUnset);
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
