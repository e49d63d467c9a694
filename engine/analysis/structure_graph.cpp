#include "engine/analysis/structure_graph.hpp"

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <utility>

namespace strapgrav {

namespace {

/// Marker of an unmatched node.
constexpr int kUnmatched = -1;

/// A target node of the refined graph: an equation, or the time-varying part
/// of one coefficient in it.
struct Target {
  std::string name;
  std::vector<int> drivers;  ///< indices into the output-connected states
};

/// Kuhn's augmenting path from column c; returns true if c got matched.
bool augment(int c, const std::vector<std::vector<int>>& adj, std::vector<int>& match_col,
             std::vector<int>& match_target, std::vector<char>& seen) {
  for (int t : adj[static_cast<std::size_t>(c)]) {
    if (seen[static_cast<std::size_t>(t)]) continue;
    seen[static_cast<std::size_t>(t)] = 1;
    const int owner = match_target[static_cast<std::size_t>(t)];
    if (owner == kUnmatched || augment(owner, adj, match_col, match_target, seen)) {
      match_col[static_cast<std::size_t>(c)] = t;
      match_target[static_cast<std::size_t>(t)] = c;
      return true;
    }
  }
  return false;
}


using detail::EdgePattern;

/// Counts the edges (state → state, state → observation) and the
/// time-varying ones into r.
void count_edges(const EdgePattern& f, const EdgePattern& h, StructureGraphResult& r) {
  const int n = f.cols;
  const int p = h.rows;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (f.nz(i, j)) {
        ++r.edges;
        if (f.tv(i, j)) ++r.time_varying_edges;
      }
  for (int i = 0; i < p; ++i)
    for (int j = 0; j < n; ++j)
      if (h.nz(i, j)) {
        ++r.edges;
        if (h.tv(i, j)) ++r.time_varying_edges;
      }
}

/// Condition 1: backward search from the observations. Returns the
/// output-connected states (full index); the others go to r.unreachable.
std::vector<int> output_connected_states(const EdgePattern& f, const EdgePattern& h,
                                         const std::vector<std::string>& state_names, StructureGraphResult& r) {
  const int n = f.cols;
  const int p = h.rows;
  std::vector<char> reaches(static_cast<std::size_t>(n), 0);
  std::deque<int> queue;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < p; ++i)
      if (h.nz(i, j)) {
        reaches[static_cast<std::size_t>(j)] = 1;
        queue.push_back(j);
        break;
      }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    for (int j = 0; j < n; ++j)
      if (!reaches[static_cast<std::size_t>(j)] && f.nz(i, j)) {
        reaches[static_cast<std::size_t>(j)] = 1;
        queue.push_back(j);
      }
  }
  std::vector<int> connected;  // output-connected states, full index
  for (int j = 0; j < n; ++j) {
    if (reaches[static_cast<std::size_t>(j)])
      connected.push_back(j);
    else
      r.unreachable.push_back(state_names[static_cast<std::size_t>(j)]);
  }
  r.output_connected = r.unreachable.empty();
  return connected;
}

/// Condition 2: the refined targets of the output-connected states (their
/// drivers as indices into `connected`).
std::vector<Target> refined_targets(const EdgePattern& f, const EdgePattern& h, const std::vector<int>& connected,
                                    const std::vector<std::string>& state_names,
                                    const std::vector<std::string>& output_names) {
  const int n = f.cols;
  const int p = h.rows;
  const int n_r = static_cast<int>(connected.size());
  std::vector<int> local(static_cast<std::size_t>(n), kUnmatched);
  for (int c = 0; c < n_r; ++c) local[static_cast<std::size_t>(connected[static_cast<std::size_t>(c)])] = c;
  std::vector<Target> targets;
  const auto add_row = [&](const EdgePattern& pat, int row, const std::string& row_name) {
    Target base{row_name, {}};
    std::vector<Target> parts;
    for (int j = 0; j < n; ++j) {
      const int c = local[static_cast<std::size_t>(j)];
      if (c == kUnmatched || !pat.nz(row, j)) continue;
      base.drivers.push_back(c);
      if (pat.tv(row, j))
        parts.push_back({row_name + " [" + state_names[static_cast<std::size_t>(j)] + "(t)]", {c}});
    }
    if (base.drivers.empty()) return;
    targets.push_back(std::move(base));
    for (Target& t : parts) targets.push_back(std::move(t));
  };
  for (int c = 0; c < n_r; ++c) {
    const int i = connected[static_cast<std::size_t>(c)];
    add_row(f, i, "d/dt " + state_names[static_cast<std::size_t>(i)]);
  }
  for (int i = 0; i < p; ++i) add_row(h, i, output_names[static_cast<std::size_t>(i)]);
  return targets;
}

/// The contractions of a deficient matching. Alternating search from the
/// unmatched states: A = the states reached, T(A) = the targets reached
/// (all matched, to states in A); then the connected components of the
/// subgraph induced by A ∪ T(A), one contraction each.
std::vector<Contraction> find_contractions(const std::vector<Target>& targets,
                                           const std::vector<std::vector<int>>& adj,
                                           const std::vector<int>& match_col, const std::vector<int>& match_target,
                                           const std::vector<int>& connected,
                                           const std::vector<std::string>& state_names) {
  const int n_r = static_cast<int>(connected.size());
  std::deque<int> queue;
  std::vector<char> col_in(static_cast<std::size_t>(n_r), 0);
  std::vector<char> target_in(targets.size(), 0);
  for (int c = 0; c < n_r; ++c)
    if (match_col[static_cast<std::size_t>(c)] == kUnmatched) {
      col_in[static_cast<std::size_t>(c)] = 1;
      queue.push_back(c);
    }
  while (!queue.empty()) {
    const int c = queue.front();
    queue.pop_front();
    for (int t : adj[static_cast<std::size_t>(c)]) {
      if (target_in[static_cast<std::size_t>(t)]) continue;
      target_in[static_cast<std::size_t>(t)] = 1;
      const int owner = match_target[static_cast<std::size_t>(t)];
      if (owner != kUnmatched && !col_in[static_cast<std::size_t>(owner)]) {
        col_in[static_cast<std::size_t>(owner)] = 1;
        queue.push_back(owner);
      }
    }
  }

  // Connected components of the subgraph induced by A ∪ T(A).
  std::vector<int> component(static_cast<std::size_t>(n_r), kUnmatched);
  int components = 0;
  for (int start = 0; start < n_r; ++start) {
    if (!col_in[static_cast<std::size_t>(start)] || component[static_cast<std::size_t>(start)] != kUnmatched)
      continue;
    component[static_cast<std::size_t>(start)] = components;
    queue.push_back(start);
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      for (int t : adj[static_cast<std::size_t>(c)])
        for (int d : targets[static_cast<std::size_t>(t)].drivers)
          if (col_in[static_cast<std::size_t>(d)] && component[static_cast<std::size_t>(d)] == kUnmatched) {
            component[static_cast<std::size_t>(d)] = components;
            queue.push_back(d);
          }
    }
    ++components;
  }
  std::vector<Contraction> contractions(static_cast<std::size_t>(components));
  for (int c = 0; c < n_r; ++c)
    if (col_in[static_cast<std::size_t>(c)])
      contractions[static_cast<std::size_t>(component[static_cast<std::size_t>(c)])].states.push_back(
          state_names[static_cast<std::size_t>(connected[static_cast<std::size_t>(c)])]);
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (!target_in[t]) continue;
    // A target of T(A) was reached from a state of A; name it in its component.
    const auto& drivers = targets[t].drivers;
    const int c = *std::find_if(drivers.begin(), drivers.end(), [&](int d) {
      return col_in[static_cast<std::size_t>(d)] != 0;
    });
    contractions[static_cast<std::size_t>(component[static_cast<std::size_t>(c)])].targets.push_back(
        targets[t].name);
  }
  return contractions;
}

}  // namespace

StructureGraph::Pattern StructureGraph::pattern(const std::vector<Eigen::MatrixXd>& m,
                                                Eigen::Index rows, Eigen::Index cols) {
  Pattern p;
  p.rows = static_cast<int>(rows);
  p.cols = static_cast<int>(cols);
  const auto size = static_cast<std::size_t>(rows * cols);
  p.nonzero.assign(size, 0);
  p.varying.assign(size, 0);
  for (const Eigen::MatrixXd& mk : m) {
    if (mk.rows() != rows || mk.cols() != cols)
      throw std::invalid_argument("StructureGraph: matrices of different sizes (" +
                                  std::to_string(mk.rows()) + "x" + std::to_string(mk.cols()) +
                                  " after " + std::to_string(rows) + "x" +
                                  std::to_string(cols) + ")");
    for (Eigen::Index i = 0; i < rows; ++i)
      for (Eigen::Index j = 0; j < cols; ++j) {
        const auto k = static_cast<std::size_t>(i * cols + j);
        if (mk(i, j) != 0.0) p.nonzero[k] = 1;
        if (mk(i, j) != m.front()(i, j)) p.varying[k] = 1;
      }
  }
  return p;
}

StructureGraph::StructureGraph(const std::vector<Eigen::MatrixXd>& f,
                               const std::vector<Eigen::MatrixXd>& h,
                               std::vector<std::string> state_names,
                               std::vector<std::string> output_names)
    : state_names_(std::move(state_names)), output_names_(std::move(output_names)) {
  if (f.empty() || h.empty())
    throw std::invalid_argument("StructureGraph: empty F or H sequence");
  const auto n = static_cast<Eigen::Index>(state_names_.size());
  const auto p = static_cast<Eigen::Index>(output_names_.size());
  if (f.front().rows() != n || f.front().cols() != n)
    throw std::invalid_argument("StructureGraph: F is " + std::to_string(f.front().rows()) + "x" +
                                std::to_string(f.front().cols()) + ", expected " +
                                std::to_string(n) + " states");
  if (h.front().rows() != p || h.front().cols() != n)
    throw std::invalid_argument("StructureGraph: H is " + std::to_string(h.front().rows()) + "x" +
                                std::to_string(h.front().cols()) + ", expected " +
                                std::to_string(p) + "x" + std::to_string(n));
  f_ = pattern(f, n, n);
  h_ = pattern(h, p, n);
}

bool StructureGraph::drives_state(int j, int i) const { return f_.nz(i, j); }
bool StructureGraph::drives_output(int j, int i) const { return h_.nz(i, j); }
bool StructureGraph::state_edge_time_varying(int j, int i) const { return f_.tv(i, j); }
bool StructureGraph::output_edge_time_varying(int j, int i) const { return h_.tv(i, j); }

StructureGraphResult StructureGraph::test() const {
  StructureGraphResult r;
  r.states = states();
  count_edges(f_, h_, r);

  // Condition 1: backward search from the observations.
  const std::vector<int> connected = output_connected_states(f_, h_, state_names_, r);
  const int n_r = static_cast<int>(connected.size());

  // Condition 2: the refined targets of the output-connected states.
  const std::vector<Target> targets = refined_targets(f_, h_, connected, state_names_, output_names_);
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n_r));
  for (std::size_t t = 0; t < targets.size(); ++t)
    for (int c : targets[t].drivers) adj[static_cast<std::size_t>(c)].push_back(static_cast<int>(t));

  std::vector<int> match_col(static_cast<std::size_t>(n_r), kUnmatched);
  std::vector<int> match_target(targets.size(), kUnmatched);
  for (int c = 0; c < n_r; ++c) {
    std::vector<char> seen(targets.size(), 0);
    if (augment(c, adj, match_col, match_target, seen)) ++r.matching;
  }
  r.deficiency_bound = static_cast<int>(r.unreachable.size()) + (n_r - r.matching);
  r.contraction_free = r.matching == n_r;
  if (r.contraction_free) return r;

  r.contractions = find_contractions(targets, adj, match_col, match_target, connected, state_names_);
  return r;
}

}  // namespace strapgrav
