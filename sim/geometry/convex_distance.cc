#include "sim/geometry/convex_distance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace sepsim::sim {
namespace {

using Vec3 = Vector3<double>;

// A vertex of the Minkowski difference w = a − b with its two support points.
struct Vertex {
  Vec3 w, a, b;
};

Vec3 SupportW(const PosedPrimitive& p, const Vec3& u_W) {
  return p.R_WB * SupportCore(*p.primitive, p.R_WB.transpose() * u_W) + p.p_WB;
}

// Support of M = A − B in direction u: a = s_A(u), b = s_B(−u).
Vertex SupportM(const PosedPrimitive& a, const PosedPrimitive& b, const Vec3& u) {
  Vertex v;
  v.a = SupportW(a, u);
  v.b = SupportW(b, -u);
  v.w = v.a - v.b;
  return v;
}

// Closest point to the origin on a simplex of 1–4 vertices (Ericson §5.1.2–5.1.6). Keeps
// only the vertices of the supporting feature, with their barycentric weights. Returns
// false when the origin is inside a (non-degenerate) tetrahedron.
struct Simplex {
  std::array<Vertex, 4> v;
  std::array<double, 4> weight{};
  int size = 0;
};

Vec3 Combination(const Simplex& s, Vec3 Vertex::*member) {
  Vec3 x = Vec3::Zero();
  for (int i = 0; i < s.size; ++i) x += s.weight[i] * (s.v[i].*member);
  return x;
}

void ReduceSegment(const Vertex& A, const Vertex& B, Simplex* out) {
  const Vec3 ab = B.w - A.w;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? -A.w.dot(ab) / l2 : 0.0;
  if (t <= 0.0) {
    *out = Simplex{{A}, {1.0}, 1};
  } else if (t >= 1.0) {
    *out = Simplex{{B}, {1.0}, 1};
  } else {
    *out = Simplex{{A, B}, {1.0 - t, t}, 2};
  }
}

void ReduceTriangle(const Vertex& A, const Vertex& B, const Vertex& C, Simplex* out) {
  const Vec3 &a = A.w, &b = B.w, &c = C.w;
  const Vec3 ab = b - a, ac = c - a, ap = -a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return void(*out = Simplex{{A}, {1.0}, 1});
  const Vec3 bp = -b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return void(*out = Simplex{{B}, {1.0}, 1});
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double t = d1 / (d1 - d3);
    return void(*out = Simplex{{A, B}, {1.0 - t, t}, 2});
  }
  const Vec3 cp = -c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return void(*out = Simplex{{C}, {1.0}, 1});
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double t = d2 / (d2 - d6);
    return void(*out = Simplex{{A, C}, {1.0 - t, t}, 2});
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return void(*out = Simplex{{B, C}, {1.0 - t, t}, 2});
  }
  const double denom = va + vb + vc;
  if (!(denom > 0.0)) {  // degenerate (collinear) triangle: best of its edges
    Simplex s1, s2;
    ReduceSegment(A, B, &s1);
    ReduceSegment(A, C, &s2);
    *out = Combination(s1, &Vertex::w).squaredNorm() <= Combination(s2, &Vertex::w).squaredNorm()
               ? s1 : s2;
    return;
  }
  const double v = vb / denom, w = vc / denom;
  *out = Simplex{{A, B, C}, {1.0 - v - w, v, w}, 3};
}

// Returns false when the origin is inside the tetrahedron.
bool ReduceTetrahedron(const Simplex& in, Simplex* out) {
  const Vertex* V = in.v.data();
  const int faces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  const double volume = (V[1].w - V[0].w).cross(V[2].w - V[0].w).dot(V[3].w - V[0].w);
  double scale = 0.0;
  for (int i = 0; i < 4; ++i) scale = std::max(scale, (V[i].w - V[0].w).norm());
  const bool degenerate = std::abs(volume) <= 1e-12 * scale * scale * scale;
  bool any = false;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : faces) {
    const Vec3 n = (V[f[1]].w - V[f[0]].w).cross(V[f[2]].w - V[f[0]].w);
    const double side_origin = -V[f[0]].w.dot(n);
    const double side_opposite = (V[f[3]].w - V[f[0]].w).dot(n);
    if (!degenerate && side_origin * side_opposite >= 0.0) continue;  // origin inside face
    any = true;
    Simplex s;
    ReduceTriangle(V[f[0]], V[f[1]], V[f[2]], &s);
    const double d2 = Combination(s, &Vertex::w).squaredNorm();
    if (d2 < best) {
      best = d2;
      *out = s;
    }
  }
  return any;
}

struct Face {
  int i, j, k;
  Vec3 n;
  double dist;
};

Face MakeFace(const std::vector<Vertex>& v, int i, int j, int k) {
  Face f{i, j, k, Vec3::UnitX(), std::numeric_limits<double>::infinity()};
  const Vec3 n = (v[j].w - v[i].w).cross(v[k].w - v[i].w);
  const double len = n.norm();
  if (len > 0.0) {
    f.n = n / len;
    f.dist = f.n.dot(v[i].w);
  }
  return f;
}

// Barycentric weights of the projection of q on triangle (a, b, c), clamped to it.
std::array<double, 3> Barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& q) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = q - a;
  const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1);
  const double d20 = v2.dot(v0), d21 = v2.dot(v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0.0)) return {1.0, 0.0, 0.0};
  double v = (d11 * d20 - d01 * d21) / den;
  double w = (d00 * d21 - d01 * d20) / den;
  v = std::clamp(v, 0.0, 1.0);
  w = std::clamp(w, 0.0, 1.0 - v);
  return {1.0 - v - w, v, w};
}

// EPA from a simplex that contains the origin (possibly on its boundary).
void Epa(const PosedPrimitive& A, const PosedPrimitive& B, const Simplex& start, double size,
         const ConvexDistanceOptions& options, ConvexDistanceResult* result) {
  std::vector<Vertex> v(start.v.begin(), start.v.begin() + start.size);
  const double eps = 1e-12 * size;
  // Grow a degenerate start to a tetrahedron.
  if (v.size() == 1) {
    const Vec3 dirs[6] = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(),
                          -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
    for (const Vec3& d : dirs) {
      const Vertex s = SupportM(A, B, d);
      if ((s.w - v[0].w).norm() > eps) {
        v.push_back(s);
        break;
      }
    }
  }
  if (v.size() == 2) {
    const Vec3 axis = (v[1].w - v[0].w).normalized();
    const Vec3 e1 = axis.cross(std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY())
                        .normalized();
    const Vec3 e2 = axis.cross(e1);
    for (int k = 0; k < 6; ++k) {
      const double ang = k * M_PI / 3.0;
      const Vertex s = SupportM(A, B, std::cos(ang) * e1 + std::sin(ang) * e2);
      const Vec3 r = s.w - v[0].w;
      if ((r - r.dot(axis) * axis).norm() > eps) {
        v.push_back(s);
        break;
      }
    }
  }
  if (v.size() == 3) {
    const Vec3 n = (v[1].w - v[0].w).cross(v[2].w - v[0].w).normalized();
    Vertex s = SupportM(A, B, n);
    if (std::abs(n.dot(s.w - v[0].w)) <= eps) s = SupportM(A, B, -n);
    v.push_back(s);
  }
  result->penetrating_cores = true;
  if (v.size() < 4) {  // M is flat or a point: the cores only touch
    result->core_distance = 0.0;
    result->core_a_W = v[0].a;
    result->core_b_W = v[0].b;
    result->converged = true;
    return;
  }
  std::vector<Face> faces;
  const int tet[4][4] = {{0, 1, 2, 3}, {0, 3, 1, 2}, {0, 2, 3, 1}, {1, 3, 2, 0}};
  for (const auto& t : tet) {
    Face f = MakeFace(v, t[0], t[1], t[2]);
    if (f.n.dot(v[t[3]].w - v[t[0]].w) > 0.0) f = MakeFace(v, t[0], t[2], t[1]);
    faces.push_back(f);
  }
  const double tol = options.penetration_tolerance * size;
  int best = 0;
  for (int iter = 0; iter < options.max_epa_iterations; ++iter) {
    ++result->iterations;
    best = 0;
    for (size_t f = 1; f < faces.size(); ++f)
      if (faces[f].dist < faces[best].dist) best = static_cast<int>(f);
    const Face nearest = faces[best];
    const Vertex s = SupportM(A, B, nearest.n);
    if (s.w.dot(nearest.n) - nearest.dist <= tol) {
      result->converged = true;
      break;
    }
    const int index = static_cast<int>(v.size());
    v.push_back(s);
    // Remove the faces that see s; keep their horizon (edges used once).
    std::vector<std::pair<int, int>> edges;
    auto add_edge = [&](int a, int b) {
      for (auto it = edges.begin(); it != edges.end(); ++it)
        if (it->first == b && it->second == a) return void(edges.erase(it));
      edges.emplace_back(a, b);
    };
    std::vector<Face> kept;
    for (const Face& f : faces) {
      if (f.n.dot(s.w - v[f.i].w) > eps) {
        add_edge(f.i, f.j);
        add_edge(f.j, f.k);
        add_edge(f.k, f.i);
      } else {
        kept.push_back(f);
      }
    }
    if (edges.empty()) {  // numerically nothing visible: stop at the current face
      v.pop_back();
      result->converged = true;
      break;
    }
    for (const auto& [a, b] : edges) kept.push_back(MakeFace(v, a, b, index));
    // A closed triangulated polytope with V vertices on its surface has 2V − 4 faces. More
    // means round-off made the visible set inconsistent (a horizon edge left unpaired);
    // the next iterations would then multiply the faces (seen: 20,000 faces after 150
    // iterations, a run that never returned). Keep the last consistent polytope: its
    // nearest face still bounds the depth from below, flagged as not converged.
    if (kept.size() + 4 > 2 * v.size()) {
      v.pop_back();
      result->converged = false;
      break;
    }
    faces.swap(kept);
  }
  best = 0;
  for (size_t f = 1; f < faces.size(); ++f)
    if (faces[f].dist < faces[best].dist) best = static_cast<int>(f);
  const Face& f = faces[best];
  const std::array<double, 3> w = Barycentric(v[f.i].w, v[f.j].w, v[f.k].w, f.dist * f.n);
  result->normal_W = f.n;
  result->core_a_W = w[0] * v[f.i].a + w[1] * v[f.j].a + w[2] * v[f.k].a;
  result->core_b_W = w[0] * v[f.i].b + w[1] * v[f.j].b + w[2] * v[f.k].b;
  result->core_distance = -f.dist;
}

ConvexDistanceResult ConvexSignedDistanceLocal(const PosedPrimitive& a, const PosedPrimitive& b,
                                               const ConvexDistanceOptions& options);

}  // namespace

ConvexDistanceResult ConvexSignedDistance(const PosedPrimitive& a_W, const PosedPrimitive& b_W,
                                          const ConvexDistanceOptions& options) {
  // Work about the midpoint of the two centres: the distance does not depend on the
  // origin, but round-off does. Trajectories put bodies tens of kilometres from W's
  // origin while the primitives are metres to a few hundred metres across; about the
  // midpoint the support points keep their full relative precision.
  const Vec3 origin_W = 0.5 * (a_W.R_WB * a_W.primitive->center_B + a_W.p_WB +
                               b_W.R_WB * b_W.primitive->center_B + b_W.p_WB);
  PosedPrimitive a = a_W, b = b_W;
  a.p_WB -= origin_W;
  b.p_WB -= origin_W;
  ConvexDistanceResult result = ConvexSignedDistanceLocal(a, b, options);
  result.core_a_W += origin_W;
  result.core_b_W += origin_W;
  return result;
}

namespace {

ConvexDistanceResult ConvexSignedDistanceLocal(const PosedPrimitive& a, const PosedPrimitive& b,
                                               const ConvexDistanceOptions& options) {
  ConvexDistanceResult result;
  const double size = a.primitive->bounding_radius + b.primitive->bounding_radius +
                      std::numeric_limits<double>::min();
  const double tol = std::max(options.distance_tolerance, 1e-13 * size);
  const Vec3 center_a = a.R_WB * a.primitive->center_B + a.p_WB;
  const Vec3 center_b = b.R_WB * b.primitive->center_B + b.p_WB;
  Vec3 dir = center_b - center_a;  // a guess of n
  if (!(dir.norm() > 0.0)) dir = Vec3::UnitX();
  Simplex s;
  s.v[0] = SupportM(a, b, dir);
  s.weight[0] = 1.0;
  s.size = 1;
  Vec3 v = s.v[0].w;
  bool overlap = false;
  for (int iter = 0; iter < options.max_gjk_iterations; ++iter) {
    ++result.iterations;
    const double vv = v.squaredNorm();
    if (vv <= (1e-14 * size) * (1e-14 * size)) {
      overlap = true;
      break;
    }
    const Vertex w = SupportM(a, b, -v);
    // Certified gap: the distance lies in [v·w/|v|, |v|].
    const double vn = std::sqrt(vv);
    result.gap = vn - v.dot(w.w) / vn;
    if (result.gap <= tol) {
      result.converged = true;
      break;
    }
    bool duplicate = false;
    for (int i = 0; i < s.size; ++i)
      if ((s.v[i].w - w.w).squaredNorm() <= (1e-15 * size) * (1e-15 * size)) duplicate = true;
    if (duplicate) {
      result.converged = true;  // numerically no further progress
      break;
    }
    // v as a point of M with its witnesses (convex combinations stay in A and B).
    const Vertex current{v, Combination(s, &Vertex::a), Combination(s, &Vertex::b)};
    s.v[s.size++] = w;
    Simplex reduced;
    if (s.size == 2) {
      ReduceSegment(s.v[0], s.v[1], &reduced);
    } else if (s.size == 3) {
      ReduceTriangle(s.v[0], s.v[1], s.v[2], &reduced);
    } else if (!ReduceTetrahedron(s, &reduced)) {
      overlap = true;
      break;
    }
    Vec3 v_new = Combination(reduced, &Vertex::w);
    if (v_new.squaredNorm() >= vv) {
      // The sub-algorithm gave no closer point although the gap test above says one
      // exists: on a flat face of M the support points are nearly coplanar and the
      // simplex becomes a sliver whose Voronoi-region tests are lost to round-off. Take
      // Gilbert's step instead, the closest point of the segment [v, w], which in exact
      // arithmetic lowers |v|² by (|v| gap)²/|v − w|² > 0, and restart the simplex from
      // that segment (its vertices are points of M with valid witnesses).
      ReduceSegment(current, w, &reduced);
      v_new = Combination(reduced, &Vertex::w);
      if (v_new.squaredNorm() >= vv) {
        // No progress even so: the step's decrease is below the round-off of |v|², which
        // happens once gap < √ε |v − w| ≤ 2√ε size ≈ 3e-8 size (near-touching cores,
        // where the direction of v is ill-conditioned). Accept that floor, with margin.
        result.converged = result.gap <= std::max(tol, 1e-7 * size);
        break;
      }
    }
    s = reduced;
    v = v_new;
  }
  if (overlap) {
    result.normal_W = dir.normalized();  // kept only if M is degenerate (touching)
    result.gap = 0.0;
    Epa(a, b, s, size, options, &result);
  } else {
    result.core_a_W = Combination(s, &Vertex::a);
    result.core_b_W = Combination(s, &Vertex::b);
    result.core_distance = v.norm();
    result.normal_W = -v / result.core_distance;
  }
  result.distance = result.core_distance - a.primitive->core_radius - b.primitive->core_radius;
  return result;
}

}  // namespace

}  // namespace sepsim::sim
