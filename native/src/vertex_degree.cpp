// Theorem 2 of Silveira & van Kreveld over the order-k candidates of a polygon without points
// inside (vertex_degree.hpp).
#include "optimaltin/vertex_degree.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace optimaltin {
namespace {

constexpr std::int32_t kImpossible = std::numeric_limits<std::int32_t>::max() / 2;

// The sub-problems below the root: directed edges in post-order (children first).
struct Nodes {
  std::vector<std::int32_t> order;
  std::vector<std::int32_t> slot;  // per directed edge: its position in order, else -1
};

class DegreeProgram {
 public:
  DegreeProgram(const OrderKCandidates& c, const OrderKSubdivision& s,
                const std::vector<std::uint8_t>& outside, std::int32_t root)
      : c_(c), s_(s), outside_(outside), root_(root) {
    collect();
  }

  // A triangulation if one exists (the feasibility program), to bound the degree from above.
  bool any_triangulation(std::vector<std::int32_t>* triangles) const {
    std::vector<std::int32_t> choice(nodes_.order.size(), -1);
    for (std::size_t p = 0; p < nodes_.order.size(); ++p) {
      std::int32_t d = nodes_.order[p];
      for (std::int32_t q = s_.left_offsets[d]; q < s_.left_offsets[d + 1] && choice[p] < 0; ++q) {
        std::int32_t ch[2];
        children(s_.left_entries[q], ch);
        bool ok = true;
        for (std::int32_t x : ch) ok &= outside_[x] || choice[nodes_.slot[x]] >= 0;
        if (ok) choice[p] = s_.left_entries[q];
      }
    }
    if (choice[nodes_.slot[root_]] < 0) return false;
    std::vector<std::int32_t> todo{root_};
    while (!todo.empty()) {
      std::int32_t e = choice[nodes_.slot[todo.back()]];
      todo.pop_back();
      triangles->push_back(e / 3);
      std::int32_t ch[2];
      children(e, ch);
      for (std::int32_t x : ch)
        if (!outside_[x]) todo.push_back(x);
    }
    return true;
  }

  // Fills the tables F for bound D; true when D is feasible.
  bool evaluate(std::int32_t D, Progress& progress) {
    bound_ = D;
    std::size_t width = static_cast<std::size_t>(D) + 1;
    if (nodes_.order.size() > (std::size_t{1} << 31) / width)
      throw std::length_error("smallest largest degree: a bound of " + std::to_string(D) +
                              " needs more than 8 GiB of tables (a vertex of the polygon must "
                              "have that many edges); lower K");
    table_.assign(nodes_.order.size() * width, kImpossible);
    edge_table_.assign(width, 1);
    edge_table_[0] = kImpossible;
    for (std::size_t p = 0; p < nodes_.order.size(); ++p) {
      std::int32_t d = nodes_.order[p];
      std::int32_t* f = &table_[p * width];
      for (std::int32_t q = s_.left_offsets[d]; q < s_.left_offsets[d + 1]; ++q) {
        std::int32_t ch[2];
        children(s_.left_entries[q], ch);
        const std::int32_t *f0 = of(ch[0]), *f1 = of(ch[1]);
        for (std::int32_t a = 2; a <= D; ++a) {
          std::int32_t m0 = f0[a - 1];
          if (m0 >= D) continue;  // w needs at least one more edge, to y
          std::int32_t v = f1[D - m0] + 1;
          if (v <= D && v < f[a]) f[a] = v;
        }
      }
      progress.tick(static_cast<double>(p) / static_cast<double>(nodes_.order.size()));
    }
    return of(root_)[D] <= D;
  }

  // The triangles of a solution of the last feasible evaluate().
  std::vector<std::int32_t> triangulation() const {
    struct Task { std::int32_t d, a, b; };  // degree at source <= a, at target <= b
    std::int32_t D = bound_;
    std::vector<std::int32_t> out;
    std::vector<Task> todo{{root_, D, D}};
    while (!todo.empty()) {
      Task t = todo.back();
      todo.pop_back();
      bool found = false;
      for (std::int32_t q = s_.left_offsets[t.d]; q < s_.left_offsets[t.d + 1] && !found; ++q) {
        std::int32_t ch[2];
        children(s_.left_entries[q], ch);
        std::int32_t m0 = of(ch[0])[t.a - 1];
        if (m0 >= D || of(ch[1])[D - m0] + 1 > t.b) continue;
        found = true;
        out.push_back(s_.left_entries[q] / 3);
        if (!outside_[ch[0]]) todo.push_back({ch[0], t.a - 1, m0});
        if (!outside_[ch[1]]) todo.push_back({ch[1], D - m0, t.b - 1});
      }
      if (!found) throw std::logic_error("minimum maximum degree: reconstruction failed");
    }
    return out;
  }

 private:
  // Entry e = 3t + i on the left of x -> y, triangle (x, y, w): the children x -> w, w -> y.
  void children(std::int32_t e, std::int32_t out[2]) const {
    std::int32_t t = e / 3, i = e % 3;
    const std::int32_t* te = &c_.triangle_edges[3 * t];
    out[0] = te[(i + 2) % 3] ^ 1;
    out[1] = te[(i + 1) % 3] ^ 1;
  }

  const std::int32_t* of(std::int32_t d) const {
    return outside_[d] ? edge_table_.data()
                       : &table_[static_cast<std::size_t>(nodes_.slot[d]) * (bound_ + 1)];
  }

  void collect() {
    nodes_.slot.assign(2 * c_.num_edges(), -1);
    std::vector<std::uint8_t> state(2 * c_.num_edges(), 0);  // 1 open, 2 done
    std::vector<std::int32_t> stack{root_};
    while (!stack.empty()) {
      std::int32_t d = stack.back();
      if (state[d] == 2) {
        stack.pop_back();
        continue;
      }
      if (state[d] == 0) {
        state[d] = 1;
        for (std::int32_t q = s_.left_offsets[d]; q < s_.left_offsets[d + 1]; ++q) {
          std::int32_t ch[2];
          children(s_.left_entries[q], ch);
          for (std::int32_t x : ch) {
            if (outside_[x]) continue;
            if (state[x] == 1) throw std::logic_error("minimum maximum degree: cycle");
            if (state[x] == 0) stack.push_back(x);
          }
        }
        continue;
      }
      state[d] = 2;
      stack.pop_back();
      nodes_.slot[d] = static_cast<std::int32_t>(nodes_.order.size());
      nodes_.order.push_back(d);
    }
  }

  const OrderKCandidates& c_;
  const OrderKSubdivision& s_;
  const std::vector<std::uint8_t>& outside_;
  std::int32_t root_;
  Nodes nodes_;
  std::int32_t bound_ = 0;
  std::vector<std::int32_t> table_, edge_table_;
};

std::int32_t max_degree(const OrderKCandidates& c, const std::vector<std::int32_t>& triangles) {
  // Every edge of a polygon triangulation is a side of one or two chosen triangles; count each
  // once through its smaller-id direction seen, by marking undirected edges.
  std::vector<std::uint8_t> seen(c.num_edges(), 0);
  std::vector<std::int32_t> degree;
  for (std::int32_t t : triangles)
    for (int i = 0; i < 3; ++i) {
      std::int32_t e = c.triangle_edges[3 * t + i] / 2;
      if (seen[e]) continue;
      seen[e] = 1;
      for (int j = 0; j < 2; ++j) {
        auto v = static_cast<std::size_t>(c.edges[2 * e + j]);
        if (degree.size() <= v) degree.resize(v + 1, 0);
        ++degree[v];
      }
    }
  return degree.empty() ? 0 : *std::max_element(degree.begin(), degree.end());
}

}  // namespace

MaxDegreeSolution optimize_max_degree(const OrderKCandidates& c, const OrderKSubdivision& s,
                                      const std::vector<std::uint8_t>& outside, std::int32_t root,
                                      Progress& progress) {
  MaxDegreeSolution out;
  DegreeProgram program(c, s, outside, root);
  std::vector<std::int32_t> any;
  if (!program.any_triangulation(&any)) {
    out.infeasible = true;
    return out;
  }
  // low is infeasible (no vertex of a triangulated polygon has degree below 2), high feasible.
  std::int32_t low = 1, high = max_degree(c, any);
  std::int32_t trial = std::min(high, 3), evaluated = -1;
  while (trial < high) {  // doubling: the tables grow with the bound, so start small
    evaluated = trial;
    if (program.evaluate(trial, progress)) {
      high = trial;
      break;
    }
    low = trial;
    trial = std::min(high, 2 * trial);
  }
  while (high - low > 1) {
    std::int32_t middle = low + (high - low) / 2;
    evaluated = middle;
    if (program.evaluate(middle, progress))
      high = middle;
    else
      low = middle;
  }
  if (evaluated != high && !program.evaluate(high, progress))
    throw std::logic_error("minimum maximum degree: the upper bound is not feasible");
  out.value = high;
  out.triangles = program.triangulation();
  return out;
}

}  // namespace optimaltin
