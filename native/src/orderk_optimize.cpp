// Stage 3 of the order-k optimizer: dynamic programs on the regions and the coupling of local
// minima between regions.
//
// Dynamic program (Theorem 1, memoized over edges): node s = directed edge x -> y stands for the
// part of the region on the left of s; a triangle (x, y, w) on that side leaves the parts left of
// x -> w and of w -> y; a fixed edge ends the recursion. Only alive triangles (order <= k) are
// tried, so each node costs O(k) and a region O(k^2) per vertex.
//
// Local minima (Theorem 3): flags (f_x, f_y) say whether the ends of s are still counted as
// minima if nothing inside gives them a lower neighbour. A vertex w is counted in exactly one
// place: at the triangle whose apex it becomes, its flag goes to one of the two children, whichever
// is better (if w is not a minimum in the optimum, the child giving it a lower neighbour proves
// it; if it is, both children agree) -- the same minimum over "who counts w" the paper writes out.
//
// Bottleneck (minimise the largest cost of a triangle, the costs being exact ranks of a measure):
// a node's value is the smallest, over its triangles, of the largest of the triangle's cost and
// its children's values; regions are independent, and the result is their maximum.
//
// Across regions the same idea is exact: a vertex v whose fixed edges all go up is a minimum iff
// no region around it gives it a lower neighbour, so the optimum is the minimum, over designating
// one region to count v, of the sum of independent region optima. A region that cannot give v a
// lower neighbour is never the better choice, so only vertices with two or more "capable"
// regions couple anything; the designations of each coupled cluster are enumerated when there are
// few, and otherwise the cluster goes to the integer program whole.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "optimaltin/orderk.hpp"
#include "optimaltin/parallel.hpp"
#include "optimaltin/union_find.hpp"

namespace optimaltin {
namespace {

constexpr std::int32_t kInfinite = std::numeric_limits<std::int32_t>::max() / 4;
constexpr std::int64_t kMaxDesignations = 4096;

class RegionSolver {
 public:
  RegionSolver(const Point* p, const std::int32_t* rank, std::size_t n,
               const OrderKCandidates& c, const OrderKSubdivision& s, OrderKObjective objective,
               const std::int32_t* cost)
      : p_(p), rank_(rank), c_(c), s_(s), minima_(objective == OrderKObjective::minima),
        bottleneck_(objective == OrderKObjective::bottleneck), cost_(cost),
        local_(2 * c.num_edges(), -1), token_(n, 0) {}

  std::vector<std::uint8_t>& tokens() { return token_; }

  // Optimal value of a simply connected region with the current tokens (+infinity when it has
  // no order-k triangulation: possible inside a polygon); appends the chosen candidate
  // triangles to `chosen` when given.
  double solve(std::int32_t region, std::vector<std::int32_t>* chosen) {
    std::int32_t root = s_.regions[region].root_edge;
    std::int32_t x = c_.edges[root & ~1], y = c_.edges[root | 1];
    if (root & 1) std::swap(x, y);
    evaluate(root);
    int flags = minima_ ? token_[x] * 2 + token_[y] : 0;
    std::int32_t count = minima_ ? mins_[local_[root]][flags] : bottleneck_ ? worst_[local_[root]] : 0;
    double value = minima_ || bottleneck_ ? static_cast<double>(count) : lens_[local_[root]];
    if (minima_ || bottleneck_ ? count >= kInfinite : std::isinf(value))
      value = std::numeric_limits<double>::infinity();
    else if (chosen)
      reconstruct(root, flags, *chosen);
    for (std::int32_t d : nodes_) local_[d] = -1;
    nodes_.clear();
    mins_.clear();
    lens_.clear();
    worst_.clear();
    state_.clear();
    return value;
  }

 private:
  bool fixed(std::int32_t d) const { return s_.edge_fixed[d / 2] != 0; }
  double length(std::int32_t d) const {
    const Point &a = p_[c_.edges[d & ~1]], &b = p_[c_.edges[(d & ~1) + 1]];
    return std::hypot(b.x - a.x, b.y - a.y);
  }

  // The triangle of entry 3t + i: its vertices x -> y (the node's edge), apex w, and children.
  struct Step {
    std::int32_t t, x, y, w, left, right;  // left: x -> w, right: w -> y
  };
  Step step(std::int32_t entry) const {
    std::int32_t t = entry / 3, i = entry % 3;
    const std::int32_t* v = &c_.triangles[3 * t];
    const std::int32_t* te = &c_.triangle_edges[3 * t];
    return {t, v[i], v[(i + 1) % 3], v[(i + 2) % 3], reverse_edge(te[(i + 2) % 3]),
            reverse_edge(te[(i + 1) % 3])};
  }

  std::int32_t node(std::int32_t d) {
    if (local_[d] < 0) {
      local_[d] = static_cast<std::int32_t>(nodes_.size());
      nodes_.push_back(d);
      state_.push_back(0);
      if (minima_) mins_.push_back({kInfinite, kInfinite, kInfinite, kInfinite});
      else if (bottleneck_) worst_.push_back(kInfinite);
      else lens_.push_back(std::numeric_limits<double>::infinity());
    }
    return local_[d];
  }

  std::int32_t min_child(std::int32_t d, int f1, int f2) const {
    return fixed(d) ? f1 + f2 : mins_[local_[d]][f1 * 2 + f2];
  }

  void compute(std::int32_t d) {
    std::int32_t me = local_[d];
    for (std::int32_t j = s_.left_offsets[d]; j < s_.left_offsets[d + 1]; ++j) {
      Step st = step(s_.left_entries[j]);
      if (minima_) {
        for (int flags = 0; flags < 4; ++flags) {
          std::int32_t v = minima_value(st, flags >> 1, flags & 1, nullptr);
          mins_[me][flags] = std::min(mins_[me][flags], v);
        }
      } else if (bottleneck_) {
        worst_[me] = std::min(worst_[me], bottleneck_value(st));
      } else {
        double v = child_length(st.left) + child_length(st.right);
        lens_[me] = std::min(lens_[me], v);
      }
    }
  }

  // The largest cost under `st`: its own and its children's (a fixed side adds nothing).
  std::int32_t bottleneck_value(const Step& st) const {
    std::int32_t v = cost_[st.t];
    if (!fixed(st.left)) v = std::max(v, worst_[local_[st.left]]);
    if (!fixed(st.right)) v = std::max(v, worst_[local_[st.right]]);
    return v;
  }

  double child_length(std::int32_t d) const {
    return fixed(d) ? 0.0 : lens_[local_[d]] + length(d);
  }

  // Value of choosing `st` under flags (fx, fy); option (if given) receives which child counts w.
  std::int32_t minima_value(const Step& st, int fx, int fy, int* option) const {
    int fx2 = fx && rank_[st.w] > rank_[st.x];
    int fy2 = fy && rank_[st.w] > rank_[st.y];
    int cw = token_[st.w] && rank_[st.x] > rank_[st.w] && rank_[st.y] > rank_[st.w];
    std::int32_t a = min_child(st.left, fx2, cw) + min_child(st.right, 0, fy2);
    std::int32_t b = min_child(st.left, fx2, 0) + min_child(st.right, cw, fy2);
    if (option) *option = a <= b ? 0 : 1;
    return std::min(std::min(a, b), kInfinite);
  }

  // Post-order evaluation of every node below `root` (explicit stack: regions can be large).
  void evaluate(std::int32_t root) {
    std::vector<std::int32_t> stack{root};
    node(root);
    while (!stack.empty()) {
      std::int32_t d = stack.back();
      std::int32_t me = local_[d];
      if (state_[me] == 2) {
        stack.pop_back();
        continue;
      }
      if (state_[me] == 0) {
        state_[me] = 1;
        for (std::int32_t j = s_.left_offsets[d]; j < s_.left_offsets[d + 1]; ++j) {
          Step st = step(s_.left_entries[j]);
          for (std::int32_t child : {st.left, st.right}) {
            if (fixed(child)) continue;
            std::int32_t cn = node(child);
            if (state_[cn] == 1) throw std::logic_error("order-k dynamic program: cycle");
            if (state_[cn] == 0) stack.push_back(child);
          }
        }
        continue;
      }
      compute(d);
      state_[me] = 2;
      stack.pop_back();
    }
  }

  void reconstruct(std::int32_t root, int root_flags, std::vector<std::int32_t>& chosen) const {
    struct Item {
      std::int32_t d;
      int flags;
    };
    std::vector<Item> stack{{root, root_flags}};
    while (!stack.empty()) {
      Item it = stack.back();
      stack.pop_back();
      std::int32_t me = local_[it.d];
      bool found = false;
      for (std::int32_t j = s_.left_offsets[it.d]; j < s_.left_offsets[it.d + 1] && !found; ++j) {
        Step st = step(s_.left_entries[j]);
        if (minima_) {
          int fx = it.flags >> 1, fy = it.flags & 1, option = 0;
          if (minima_value(st, fx, fy, &option) != mins_[me][it.flags]) continue;
          int fx2 = fx && rank_[st.w] > rank_[st.x];
          int fy2 = fy && rank_[st.w] > rank_[st.y];
          int cw = token_[st.w] && rank_[st.x] > rank_[st.w] && rank_[st.y] > rank_[st.w];
          if (!fixed(st.left)) stack.push_back({st.left, fx2 * 2 + (option == 0 ? cw : 0)});
          if (!fixed(st.right)) stack.push_back({st.right, (option == 1 ? cw : 0) * 2 + fy2});
        } else if (bottleneck_) {
          if (bottleneck_value(st) != worst_[me]) continue;
          if (!fixed(st.left)) stack.push_back({st.left, 0});
          if (!fixed(st.right)) stack.push_back({st.right, 0});
        } else {
          if (child_length(st.left) + child_length(st.right) != lens_[me]) continue;
          if (!fixed(st.left)) stack.push_back({st.left, 0});
          if (!fixed(st.right)) stack.push_back({st.right, 0});
        }
        chosen.push_back(st.t);
        found = true;
      }
      if (!found) throw std::logic_error("order-k dynamic program: lost optimum");
    }
  }

  const Point* p_;
  const std::int32_t* rank_;
  const OrderKCandidates& c_;
  const OrderKSubdivision& s_;
  bool minima_, bottleneck_;
  const std::int32_t* cost_;
  std::vector<std::int32_t> local_, nodes_;
  std::vector<std::uint8_t> state_, token_;
  std::vector<std::array<std::int32_t, 4>> mins_;
  std::vector<double> lens_;
  std::vector<std::int32_t> worst_;
};

// What the dynamic programs of one block of work items found; blocks are merged in order, so the
// result (sums included) is the same for any number of threads.
struct BlockResult {
  double value = 0;  // sum of the block's optima (for bottleneck the largest)
  std::vector<std::int32_t> triangles;
  std::vector<std::vector<std::int32_t>> hard_faces, hard_face_tokens;
  std::int64_t enumerated_clusters = 0;
  bool infeasible = false;
};

// Calls item(i, solver, result) for i = 0 .. items - 1 on the threads, in blocks, each thread
// with its own solver; returns the blocks' results in order, each value starting at `start`.
template <class MakeSolver, class Item>
std::vector<BlockResult> in_blocks(std::size_t items, double start, unsigned threads,
                                   Progress& progress, MakeSolver&& make_solver, Item&& item) {
  constexpr std::size_t kBlock = 2048;
  std::size_t blocks = (items + kBlock - 1) / kBlock;
  std::vector<BlockResult> results(blocks);
  for (BlockResult& b : results) b.value = start;
  threads = static_cast<unsigned>(std::max<std::size_t>(1, std::min<std::size_t>(threads, blocks)));
  std::atomic<std::size_t> next{0};
  run_on_threads(threads, [&](unsigned w, const std::atomic<bool>& stop) {
    RegionSolver solver = make_solver();
    for (std::size_t b; !stop && (b = next++) < blocks;) {
      for (std::size_t i = b * kBlock; i < std::min(items, (b + 1) * kBlock); ++i)
        item(i, solver, results[b]);
      if (w == 0) progress.tick(static_cast<double>(b) / static_cast<double>(blocks));
    }
  });
  return results;
}

// Appends the blocks' triangles and faces to `out`; returns their values in block order.
std::vector<double> gather(std::vector<BlockResult>& blocks, OrderKSolution& out) {
  std::vector<double> values;
  for (BlockResult& b : blocks) {
    out.triangles.insert(out.triangles.end(), b.triangles.begin(), b.triangles.end());
    for (auto& f : b.hard_faces) out.hard_faces.push_back(std::move(f));
    for (auto& t : b.hard_face_tokens) out.hard_face_tokens.push_back(std::move(t));
    out.enumerated_clusters += b.enumerated_clusters;
    out.infeasible |= b.infeasible;
    values.push_back(b.value);
  }
  return values;
}

}  // namespace

OrderKSolution order_k_optimize(const Point* points, const std::int32_t* rank, std::size_t n,
                                const std::uint8_t* boundary, const OrderKCandidates& c,
                                const OrderKSubdivision& s, OrderKObjective objective,
                                bool hull_minima, Progress& progress,
                                const std::int32_t* triangle_cost, int threads) {
  OrderKSolution out;
  unsigned workers = threads > 0 ? static_cast<unsigned>(threads)
                                 : std::max(1u, std::thread::hardware_concurrency());
  if (objective == OrderKObjective::bottleneck && triangle_cost == nullptr)
    throw std::invalid_argument("order_k_optimize: the bottleneck objective needs costs");
  auto make_solver = [&] { return RegionSolver(points, rank, n, c, s, objective, triangle_cost); };
  std::size_t nr = s.regions.size();
  // Bottleneck and length: every simply connected region on its own.
  bool bottleneck = objective == OrderKObjective::bottleneck;
  auto each_region = [&](double start) {
    auto blocks = in_blocks(nr, bottleneck ? -1.0 : 0.0, workers, progress, make_solver,
                            [&](std::size_t r, RegionSolver& solver, BlockResult& res) {
      if (!s.regions[r].simply_connected()) {
        res.hard_faces.push_back({static_cast<std::int32_t>(r)});
        res.hard_face_tokens.emplace_back();
        return;
      }
      double v = solver.solve(static_cast<std::int32_t>(r), &res.triangles);
      res.value = bottleneck ? std::max(res.value, v) : res.value + v;
    });
    double value = start;
    for (double v : gather(blocks, out)) value = bottleneck ? std::max(value, v) : value + v;
    return value;
  };
  if (bottleneck) {
    out.dp_value = each_region(-1);  // -1: no triangle yet
    out.infeasible = std::isinf(out.dp_value);
    return out;
  }
  if (objective == OrderKObjective::length) {
    for (std::size_t e = 0; e < c.num_edges(); ++e)
      if (s.edge_fixed[e]) {
        const Point &a = points[c.edges[2 * e]], &b = points[c.edges[2 * e + 1]];
        out.dp_value += std::hypot(b.x - a.x, b.y - a.y);
      }
    out.dp_value = each_region(out.dp_value);
    out.infeasible = std::isinf(out.dp_value);
    return out;
  }

  // Which vertices can be minima, and which regions can give them a lower neighbour.
  std::vector<std::uint8_t> countable(n, 1);
  if (!hull_minima)
    for (std::size_t v = 0; v < n; ++v) countable[v] = !boundary[v];
  // The regions that can give each vertex a lower neighbour, grouped by vertex (a counting sort
  // by vertex, then each vertex's few regions in increasing order, once each).
  std::vector<std::int32_t> capable_begin(n + 1, 0), capable;
  auto each_lower_edge = [&](auto&& f) {
    for (std::size_t e = 0; e < c.num_edges(); ++e) {
      if (!s.edge_alive[e]) continue;
      std::int32_t a = c.edges[2 * e], b = c.edges[2 * e + 1];
      f(e, rank[a] > rank[b] ? a : b);
    }
  };
  each_lower_edge([&](std::size_t e, std::int32_t high) {
    if (s.edge_fixed[e]) countable[high] = 0;  // a fixed lower neighbour: never a minimum
    else ++capable_begin[high + 1];
  });
  for (std::size_t v = 0; v < n; ++v) capable_begin[v + 1] += capable_begin[v];
  capable.resize(capable_begin[n]);
  {
    std::vector<std::int32_t> fill(capable_begin.begin(), capable_begin.end() - 1);
    each_lower_edge([&](std::size_t e, std::int32_t high) {
      if (!s.edge_fixed[e]) capable[fill[high]++] = s.edge_region[e];
    });
  }
  std::size_t kept = 0;
  for (std::size_t v = 0; v < n; ++v) {
    auto first = capable.begin() + capable_begin[v], last = capable.begin() + capable_begin[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    capable_begin[v] = static_cast<std::int32_t>(kept);  // kept <= first: compacting in place
    for (auto it = first; it != last; ++it) capable[kept++] = *it;
  }
  capable_begin[n] = static_cast<std::int32_t>(kept);
  capable.resize(kept);

  std::vector<std::int32_t> designated(n, -1);
  std::vector<std::int32_t> ambiguous;                 // coupled vertices
  std::vector<std::vector<std::int32_t>> choices;      // their capable regions
  UnionFind clusters(nr);
  std::int64_t certain = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!countable[i]) continue;
    std::int32_t begin = capable_begin[i], end = capable_begin[i + 1];
    if (end == begin) {
      ++certain;  // no lower neighbour possible in any order-k triangulation
    } else if (end - begin == 1) {
      designated[i] = capable[begin];
    } else {
      ambiguous.push_back(static_cast<std::int32_t>(i));
      choices.emplace_back(capable.begin() + begin, capable.begin() + end);
      for (std::int32_t q = begin; q < end; ++q) clusters.unite(capable[begin], capable[q]);
    }
  }
  out.coupled_vertices = static_cast<std::int64_t>(ambiguous.size());
  out.dp_value = static_cast<double>(certain);

  // Regions grouped by cluster; designated vertices grouped by region.
  std::vector<std::vector<std::int32_t>> members(nr), region_tokens(nr), cluster_ambiguous(nr);
  for (std::size_t r = 0; r < nr; ++r) members[clusters.find(static_cast<std::int32_t>(r))].push_back(static_cast<std::int32_t>(r));
  for (std::size_t v = 0; v < n; ++v)
    if (designated[v] >= 0) region_tokens[designated[v]].push_back(static_cast<std::int32_t>(v));
  for (std::size_t a = 0; a < ambiguous.size(); ++a)
    cluster_ambiguous[clusters.find(choices[a][0])].push_back(static_cast<std::int32_t>(a));

  auto solve_with = [&](RegionSolver& solver, std::int32_t r,
                        const std::vector<std::int32_t>& extra, std::vector<std::int32_t>* chosen) {
    auto& token = solver.tokens();
    for (std::int32_t v : region_tokens[r]) token[v] = 1;
    for (std::int32_t v : extra) token[v] = 1;
    double value = solver.solve(r, chosen);
    for (std::int32_t v : region_tokens[r]) token[v] = 0;
    for (std::int32_t v : extra) token[v] = 0;
    return value;
  };
  auto dp_region = [&](std::int32_t r) {
    return s.regions[r].simply_connected() && !s.regions[r].repeated_vertex;
  };

  std::vector<std::int32_t> roots;
  for (std::size_t r = 0; r < nr; ++r)
    if (!members[r].empty()) roots.push_back(static_cast<std::int32_t>(r));
  auto blocks = in_blocks(roots.size(), 0.0, workers, progress, make_solver,
                          [&](std::size_t item, RegionSolver& solver, BlockResult& res) {
    std::int32_t root = roots[item];
    const auto& regs = members[root];
    const auto& amb = cluster_ambiguous[root];
    bool all_dp = std::all_of(regs.begin(), regs.end(), dp_region);
    std::int64_t combos = 1;
    for (std::int32_t a : amb) combos = std::min<std::int64_t>(combos * static_cast<std::int64_t>(choices[a].size()), kMaxDesignations + 1);
    if (!all_dp || combos > kMaxDesignations) {
      res.hard_faces.push_back(regs);
      std::vector<std::int32_t> tokens;
      for (std::int32_t r : regs) tokens.insert(tokens.end(), region_tokens[r].begin(), region_tokens[r].end());
      for (std::int32_t a : amb) tokens.push_back(ambiguous[a]);
      res.hard_face_tokens.push_back(std::move(tokens));
      return;
    }
    if (amb.empty()) {
      res.value += solve_with(solver, regs[0], {}, &res.triangles);
      return;
    }
    // Enumerate designations of the cluster's coupled vertices; memoize per (region, subset).
    ++res.enumerated_clusters;
    std::unordered_map<std::int64_t, double> memo;
    std::vector<std::size_t> pick(amb.size(), 0), best_pick;
    double best = std::numeric_limits<double>::infinity();
    auto assigned = [&](std::int32_t r, const std::vector<std::size_t>& choice) {
      std::vector<std::int32_t> extra;
      std::int64_t mask = 0;
      for (std::size_t q = 0; q < amb.size(); ++q)
        if (choices[amb[q]][choice[q]] == r) extra.push_back(ambiguous[amb[q]]), mask |= std::int64_t{1} << q;
      return std::make_pair(extra, mask);
    };
    while (true) {
      double total = 0;
      for (std::int32_t r : regs) {
        auto [extra, mask] = assigned(r, pick);
        std::int64_t key = (static_cast<std::int64_t>(r) << 13) | mask;
        auto it = memo.find(key);
        if (it == memo.end()) it = memo.emplace(key, solve_with(solver, r, extra, nullptr)).first;
        total += it->second;
      }
      if (total < best) best = total, best_pick = pick;
      std::size_t q = 0;
      while (q < amb.size() && ++pick[q] == choices[amb[q]].size()) pick[q++] = 0;
      if (q == amb.size()) break;
    }
    if (std::isinf(best)) {
      res.infeasible = true;
      return;
    }
    for (std::int32_t r : regs) solve_with(solver, r, assigned(r, best_pick).first, &res.triangles);
    res.value += best;
  });
  for (double v : gather(blocks, out)) out.dp_value += v;
  out.infeasible |= std::isinf(out.dp_value);
  return out;
}

std::vector<std::uint8_t> hull_vertices(const Triangulation& dt, std::size_t n) {
  std::vector<std::uint8_t> hull(n, 0);
  for (std::size_t h = 0; h < dt.halfedges.size(); ++h)
    if (dt.halfedges[h] < 0)
      hull[dt.triangles[h]] = hull[dt.triangles[next_halfedge(static_cast<std::int32_t>(h))]] = 1;
  return hull;
}

}  // namespace optimaltin
