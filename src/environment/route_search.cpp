#include "urbanflight/environment/route_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>

namespace urbanflight {
namespace {

struct Lattice {
  Vec3 origin;  // node (0, 0, 0)
  double h = 4.0, v = 4.0;
  int nx = 0, ny = 0, nz = 0;
  std::size_t size() const { return std::size_t(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const { return (std::size_t(k) * nx + i) * ny + j; }
  Vec3 point(int i, int j, int k) const { return origin + Vec3(i * h, j * h, k * v); }
  void unpack(std::size_t idx, int* i, int* j, int* k) const {
    *j = int(idx % ny);
    *i = int((idx / ny) % nx);
    *k = int(idx / (std::size_t(ny) * nx));
  }
};

double path_length(const std::vector<Vec3>& p) {
  double s = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i] - p[i - 1]).norm();
  return s;
}

// Horizontal distance (chamfer 1-sqrt2) from every free node to the nearest
// blocked node on its level, capped at `cap`.
std::vector<float> clearance_field(const Lattice& L, const std::vector<std::uint8_t>& free, double cap) {
  std::vector<float> d(L.size());
  const float inf = float(cap);
  const float a = float(L.h), b = float(L.h * std::sqrt(2.0));
  for (int k = 0; k < L.nz; ++k) {
    for (int i = 0; i < L.nx; ++i)
      for (int j = 0; j < L.ny; ++j) d[L.index(i, j, k)] = free[L.index(i, j, k)] ? inf : 0.0f;
    auto relax = [&](int i, int j, int di, int dj, float w) {
      const int i2 = i + di, j2 = j + dj;
      if (i2 < 0 || j2 < 0 || i2 >= L.nx || j2 >= L.ny) return;
      float& x = d[L.index(i, j, k)];
      x = std::min(x, d[L.index(i2, j2, k)] + w);
    };
    for (int i = 0; i < L.nx; ++i)
      for (int j = 0; j < L.ny; ++j) {
        relax(i, j, -1, 0, a);
        relax(i, j, 0, -1, a);
        relax(i, j, -1, -1, b);
        relax(i, j, -1, 1, b);
      }
    for (int i = L.nx - 1; i >= 0; --i)
      for (int j = L.ny - 1; j >= 0; --j) {
        relax(i, j, 1, 0, a);
        relax(i, j, 0, 1, a);
        relax(i, j, 1, 1, b);
        relax(i, j, 1, -1, b);
      }
  }
  return d;
}

}  // namespace

Status RouteSearchParams::validate() const noexcept {
  if (!std::isfinite(resolution_m) || resolution_m <= 0.1)
    return Status::invalid("route.resolution_m", resolution_m, "must be finite and > 0.1 m");
  if (!std::isfinite(vertical_resolution_m) || vertical_resolution_m <= 0.1)
    return Status::invalid("route.vertical_resolution_m", vertical_resolution_m,
                           "must be finite and > 0.1 m");
  URBANFLIGHT_RETURN_IF_ERROR(require_nonnegative("route.clearance_weight", clearance_weight));
  URBANFLIGHT_RETURN_IF_ERROR(require_positive("route.clearance_radius_m", clearance_radius_m));
  if (max_expansions < 1)
    return Status::invalid("route.max_expansions", double(max_expansions), "must be >= 1");
  return Status::ok();
}

void prune_line_of_sight(const OccupancyMap& map, const std::vector<Vec3>& path,
                         std::vector<Vec3>* waypoints) {
  waypoints->clear();
  if (path.empty()) return;
  std::size_t i = 0;
  waypoints->push_back(path[0]);
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !map.segment_free(path[i], path[j])) --j;
    waypoints->push_back(path[j]);
    i = j;
  }
}

Status find_route(const OccupancyMap& map, const Vec3& start, const Vec3& goal,
                  const RouteSearchParams& params, RouteSearchResult* out) {
  URBANFLIGHT_RETURN_IF_ERROR(params.validate());
  if (!map.built()) return Status::make(StatusCode::kInvalidInput, "map: not built");
  if (!all_finite(start)) return Status::make(StatusCode::kInvalidInput, "start: must be finite");
  if (!all_finite(goal)) return Status::make(StatusCode::kInvalidInput, "goal: must be finite");
  const OccupancyParams& mp = map.params();
  if (map.occupied(start))
    return Status::make(StatusCode::kInvalidInput,
                        "start = (%.2f, %.2f, %.2f): inside a building (inflated by %.2f m), below "
                        "%.1f m, above %.1f m or off the map",
                        start.x(), start.y(), start.z(), mp.inflation_m, mp.ground_clearance_m, mp.ceiling_m);
  if (map.occupied(goal))
    return Status::make(StatusCode::kInvalidInput,
                        "goal = (%.2f, %.2f, %.2f): inside a building (inflated by %.2f m), below "
                        "%.1f m, above %.1f m or off the map",
                        goal.x(), goal.y(), goal.z(), mp.inflation_m, mp.ground_clearance_m, mp.ceiling_m);
  *out = RouteSearchResult{};
  if (map.segment_free(start, goal)) {
    out->raw_path_m = {start, goal};
    out->waypoints_m = out->raw_path_m;
    out->raw_length_m = out->pruned_length_m = (goal - start).norm();
    return Status::ok();
  }

  Lattice L;
  L.h = params.resolution_m;
  L.v = params.vertical_resolution_m;
  const Vec2 lo = map.min_xy_m(), hi = map.max_xy_m();
  L.origin = Vec3(lo.x() + 0.5 * L.h, lo.y() + 0.5 * L.h, mp.ground_clearance_m + 0.5 * L.v);
  L.nx = std::max(1, int((hi.x() - lo.x()) / L.h));
  L.ny = std::max(1, int((hi.y() - lo.y()) / L.h));
  L.nz = std::max(1, int((mp.ceiling_m - mp.ground_clearance_m) / L.v));
  if (L.size() > 40'000'000)
    return Status::make(StatusCode::kInvalidInput,
                        "route.resolution_m = %g: lattice of %zu nodes is too large", L.h, L.size());

  std::vector<std::uint8_t> free(L.size());
  for (int k = 0; k < L.nz; ++k)
    for (int i = 0; i < L.nx; ++i)
      for (int j = 0; j < L.ny; ++j) free[L.index(i, j, k)] = !map.occupied(L.point(i, j, k));
  const std::vector<float> clearance = clearance_field(L, free, params.clearance_radius_m);

  // Attach start and goal to the nearest free nodes they can see.
  auto attach = [&](const Vec3& p, std::size_t* node) {
    const int ci = int(std::floor((p.x() - L.origin.x()) / L.h + 0.5));
    const int cj = int(std::floor((p.y() - L.origin.y()) / L.h + 0.5));
    const int ck = int(std::floor((p.z() - L.origin.z()) / L.v + 0.5));
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r <= 3 && !std::isfinite(best); ++r)
      for (int i = ci - r; i <= ci + r; ++i)
        for (int j = cj - r; j <= cj + r; ++j)
          for (int k = ck - r; k <= ck + r; ++k) {
            if (i < 0 || j < 0 || k < 0 || i >= L.nx || j >= L.ny || k >= L.nz) continue;
            const std::size_t idx = L.index(i, j, k);
            const double d = (L.point(i, j, k) - p).norm();
            if (free[idx] && d < best && map.segment_free(p, L.point(i, j, k))) {
              best = d;
              *node = idx;
            }
          }
    return std::isfinite(best);
  };
  std::size_t s_node = 0, g_node = 0;
  if (!attach(start, &s_node) || !attach(goal, &g_node))
    return Status::make(StatusCode::kInfeasible,
                        "route: start or goal is enclosed (no free lattice node within reach)");

  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> g(L.size(), inf);
  std::vector<std::int32_t> parent(L.size(), -1);
  std::vector<std::uint8_t> closed(L.size(), 0);
  using Item = std::pair<float, std::uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  int gi, gj, gk;
  L.unpack(g_node, &gi, &gj, &gk);
  const Vec3 target = L.point(gi, gj, gk);
  g[s_node] = 0.0f;
  {
    int i, j, k;
    L.unpack(s_node, &i, &j, &k);
    open.push({float((L.point(i, j, k) - target).norm()), std::uint32_t(s_node)});
  }
  long expansions = 0;
  bool found = false;
  while (!open.empty()) {
    const std::size_t cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == g_node) {
      found = true;
      break;
    }
    if (++expansions > params.max_expansions) break;
    int i, j, k;
    L.unpack(cur, &i, &j, &k);
    const Vec3 p = L.point(i, j, k);
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          if (di == 0 && dj == 0 && dk == 0) continue;
          const int i2 = i + di, j2 = j + dj, k2 = k + dk;
          if (i2 < 0 || j2 < 0 || k2 < 0 || i2 >= L.nx || j2 >= L.ny || k2 >= L.nz) continue;
          const std::size_t nb = L.index(i2, j2, k2);
          if (!free[nb] || closed[nb]) continue;
          const Vec3 q = L.point(i2, j2, k2);
          if ((di != 0 && dj != 0) || dk != 0) {
            if (!map.segment_free(p, q)) continue;  // diagonal steps may clip a corner
          }
          const double len = (q - p).norm();
          const double closeness = std::max(0.0, 1.0 - double(clearance[nb]) / params.clearance_radius_m);
          const float cand = g[cur] + float(len * (1.0 + params.clearance_weight * closeness));
          if (cand < g[nb]) {
            g[nb] = cand;
            parent[nb] = std::int32_t(cur);
            open.push({cand + float((q - target).norm()), std::uint32_t(nb)});
          }
        }
  }
  out->expansions = expansions;
  if (!found) {
    if (expansions > params.max_expansions)
      return Status::make(StatusCode::kInfeasible, "route: search exhausted max_expansions = %ld",
                          params.max_expansions);
    return Status::make(StatusCode::kInfeasible,
                        "route: goal (%.1f, %.1f, %.1f) is unreachable from the start (enclosed)", goal.x(),
                        goal.y(), goal.z());
  }
  std::vector<Vec3> rev;
  for (std::int64_t n = std::int64_t(g_node); n >= 0; n = parent[std::size_t(n)]) {
    int i, j, k;
    L.unpack(std::size_t(n), &i, &j, &k);
    rev.push_back(L.point(i, j, k));
  }
  out->raw_path_m.push_back(start);
  out->raw_path_m.insert(out->raw_path_m.end(), rev.rbegin(), rev.rend());
  out->raw_path_m.push_back(goal);
  prune_line_of_sight(map, out->raw_path_m, &out->waypoints_m);
  out->raw_length_m = path_length(out->raw_path_m);
  out->pruned_length_m = path_length(out->waypoints_m);
  return Status::ok();
}

}  // namespace urbanflight
