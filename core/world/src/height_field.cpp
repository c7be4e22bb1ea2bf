#include "auvlab/world/height_field.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace auvlab {

namespace {

/// Grid coordinates of sorted values: the distinct values (within tol) must be evenly spaced.
bool regularAxis(std::vector<double> v, double tol, double* origin, double* step, int* count) {
  std::sort(v.begin(), v.end());
  int n = 1;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] - v[i - 1] > tol) ++n;
  if (n < 2) return false;
  *origin = v.front();
  *step = (v.back() - v.front()) / (n - 1);
  *count = n;
  return *step > 2 * tol;
}

}  // namespace

std::shared_ptr<const HeightField> HeightField::detect(const TriangleMesh& mesh,
                                                       const std::vector<int>& object_of,
                                                       std::string* why_not) {
  const auto fail = [&](const std::string& reason) {
    if (why_not) *why_not = reason;
    return std::shared_ptr<const HeightField>();
  };
  if (mesh.vertices.size() < 4 || mesh.triangles.empty()) return fail("too few vertices for a grid");
  std::vector<double> xs, ys;
  for (const auto& v : mesh.vertices) {
    xs.push_back(v.x());
    ys.push_back(v.y());
  }
  const Aabb box = mesh.bounds();
  const double tol = 1e-6 * std::max(1.0, (box.max - box.min).head<2>().maxCoeff());
  auto field = std::make_shared<HeightField>();
  HeightField& f = *field;
  int vx = 0, vy = 0;
  if (!regularAxis(xs, tol, &f.x0_, &f.dx_, &vx) || !regularAxis(ys, tol, &f.y0_, &f.dy_, &vy))
    return fail("vertices not on a regular x-y grid");
  // Each vertex's grid node; one vertex per node.
  std::vector<int> node_of(mesh.vertices.size());
  std::vector<char> taken(static_cast<std::size_t>(vx) * static_cast<std::size_t>(vy), 0);
  for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
    const double gi = (mesh.vertices[k].x() - f.x0_) / f.dx_, gj = (mesh.vertices[k].y() - f.y0_) / f.dy_;
    const long i = std::lround(gi), j = std::lround(gj);
    if (std::abs(gi - static_cast<double>(i)) > 0.01 || std::abs(gj - static_cast<double>(j)) > 0.01)
      return fail("vertices not on a regular x-y grid");
    const int node = static_cast<int>(j * vx + i);
    if (taken[static_cast<std::size_t>(node)]++)
      return fail("two vertices over one grid node (heights not single-valued)");
    node_of[k] = node;
  }
  if (taken.size() != mesh.vertices.size())
    return fail(std::to_string(mesh.vertices.size()) + " vertices for a " + std::to_string(vx) + " x " +
                std::to_string(vy) + " grid (heights not single-valued)");
  f.nx_ = vx - 1;
  f.ny_ = vy - 1;
  const std::size_t cells = static_cast<std::size_t>(f.nx_) * static_cast<std::size_t>(f.ny_);
  if (mesh.triangles.size() != 2 * cells)
    return fail(std::to_string(mesh.triangles.size()) + " triangles for " + std::to_string(cells) + " cells");
  f.triangles_.assign(2 * cells, Triangle{});
  std::vector<int> filled(cells, 0), corners(cells, 0);  // corners: a bit per corner used, per triangle
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    int i0 = vx, j0 = vy, mask = 0;
    for (int k = 0; k < 3; ++k) {
      const int node = node_of[static_cast<std::size_t>(mesh.triangles[t][k])];
      i0 = std::min(i0, node % vx);
      j0 = std::min(j0, node / vx);
    }
    for (int k = 0; k < 3; ++k) {
      const int node = node_of[static_cast<std::size_t>(mesh.triangles[t][k])];
      const int di = node % vx - i0, dj = node / vx - j0;
      if (di > 1 || dj > 1 || i0 >= f.nx_ || j0 >= f.ny_) return fail("a triangle spans more than one cell");
      mask |= 1 << (2 * dj + di);
    }
    const std::size_t cell = static_cast<std::size_t>(j0) * static_cast<std::size_t>(f.nx_) + i0;
    if (__builtin_popcount(static_cast<unsigned>(mask)) != 3 || filled[cell] == 2)
      return fail("a cell without exactly two triangles");
    // The two triangles of a cell miss opposite corners (they share a diagonal and tile the cell).
    if (filled[cell] == 1 && (corners[cell] ^ mask) != 0b1001 && (corners[cell] ^ mask) != 0b0110)
      return fail("a cell whose two triangles overlap");
    corners[cell] = mask;
    Triangle& out = f.triangles_[2 * cell + static_cast<std::size_t>(filled[cell]++)];
    for (int k = 0; k < 3; ++k)
      out.p_W[static_cast<std::size_t>(k)] = mesh.vertices[static_cast<std::size_t>(mesh.triangles[t][k])];
    out.object = object_of.at(t);
  }
  f.cell_box_.assign(cells, Aabb{});
  f.bx_ = (f.nx_ + kBlock - 1) / kBlock;
  f.by_ = (f.ny_ + kBlock - 1) / kBlock;
  f.block_box_.assign(static_cast<std::size_t>(f.bx_) * static_cast<std::size_t>(f.by_), Aabb{});
  for (std::size_t c = 0; c < cells; ++c) {
    for (std::size_t h = 0; h < 2; ++h)
      for (const Vec3& p : f.triangles_[2 * c + h].p_W) f.cell_box_[c].extend(p);
    const std::size_t i = c % static_cast<std::size_t>(f.nx_), j = c / static_cast<std::size_t>(f.nx_);
    Aabb& block = f.block_box_[(j / kBlock) * static_cast<std::size_t>(f.bx_) + i / kBlock];
    block.extend(f.cell_box_[c].min);
    block.extend(f.cell_box_[c].max);
  }
  return field;
}

std::string HeightField::describe() const {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%d x %d cells of %.3g x %.3g m", nx_, ny_, dx_, dy_);
  return buf;
}

/// One query's state: the bound shrinks as triangles are found.
struct HeightField::Search {
  const HeightField& field;
  Vec3 a, b;
  double radius, limit, slack;
  Aabb box;  // the capsule's
  double smallest = std::numeric_limits<double>::infinity();
  std::vector<HeightFieldCandidate>* out;

  double bound() const { return std::min(limit, smallest + slack * (1.0 + std::abs(smallest))); }
  // Box distances are rounded; the margin keeps them below the true distance.
  static double lower(double d) { return d - 1e-9 * (1.0 + d); }

  void visitCell(std::size_t cell) {
    if (lower(field.cell_box_[cell].distance(box)) > bound()) return;
    for (std::size_t h = 0; h < 2; ++h) {
      const Triangle& t = field.triangles_[2 * cell + h];
      const double d = lower(segmentTriangleDistance(a, b, t.p_W[0], t.p_W[1], t.p_W[2]) - radius);
      if (d > bound()) continue;
      smallest = std::min(smallest, d);
      out->push_back({d, static_cast<int>(2 * cell + h)});
    }
  }

  void visitBlock(int bi, int bj) {
    const int i_end = std::min(field.nx_, (bi + 1) * kBlock), j_end = std::min(field.ny_, (bj + 1) * kBlock);
    for (int j = bj * kBlock; j < j_end; ++j)
      for (int i = bi * kBlock; i < i_end; ++i)
        visitCell(static_cast<std::size_t>(j) * static_cast<std::size_t>(field.nx_) +
                  static_cast<std::size_t>(i));
  }

  void run() {
    const auto index = [](double v, int n) {
      return static_cast<int>(std::clamp(std::floor(v), 0.0, static_cast<double>(n - 1)));
    };
    const double wx = kBlock * field.dx_, wy = kBlock * field.dy_;
    // First the block under the query's centre: what it holds bounds the window of the others.
    const Vec3 centre = 0.5 * (box.min + box.max);
    const int first = index((centre.y() - field.y0_) / wy, field.by_) * field.bx_ +
                      index((centre.x() - field.x0_) / wx, field.bx_);
    visitBlock(first % field.bx_, first / field.bx_);
    // Blocks whose x-y footprint lies within the bound of the query's, one cell wider against rounding.
    const double reach = bound() + std::max(field.dx_, field.dy_);
    const int i0 = index((box.min.x() - reach - field.x0_) / wx, field.bx_);
    const int i1 = index((box.max.x() + reach - field.x0_) / wx, field.bx_);
    const int j0 = index((box.min.y() - reach - field.y0_) / wy, field.by_);
    const int j1 = index((box.max.y() + reach - field.y0_) / wy, field.by_);
    std::vector<std::pair<double, int>> blocks;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const int k = j * field.bx_ + i;
        const double d = lower(field.block_box_[static_cast<std::size_t>(k)].distance(box));
        if (k != first && d <= bound()) blocks.emplace_back(d, k);
      }
    std::sort(blocks.begin(), blocks.end());
    for (const auto& [d, k] : blocks) {
      if (d > bound()) break;
      visitBlock(k % field.bx_, k / field.bx_);
    }
    const double final_bound = bound();
    out->erase(
        std::remove_if(out->begin(), out->end(), [&](const auto& c) { return c.lower_bound > final_bound; }),
        out->end());
    std::sort(out->begin(), out->end(), [](const auto& x, const auto& y) {
      return x.lower_bound < y.lower_bound || (x.lower_bound == y.lower_bound && x.triangle < y.triangle);
    });
  }
};

double HeightField::nearCapsule(const Vec3& a_W, const Vec3& b_W, double radius, double limit, double slack,
                                std::vector<HeightFieldCandidate>* out) const {
  out->clear();
  Search s{*this, a_W, b_W, radius, limit, slack, {}, std::numeric_limits<double>::infinity(), out};
  s.box.extend(a_W.cwiseMin(b_W) - Vec3::Constant(radius));
  s.box.extend(a_W.cwiseMax(b_W) + Vec3::Constant(radius));
  s.run();
  return s.bound();
}

}  // namespace auvlab
