// The batch kernel, written once for any number of lanes: included by the sphere_kernel_*
// sources inside a namespace of their own, with MRTMP_LANES set, and compiled with the
// instruction set they name. GCC's vector extensions map each vf to one register.
//
// Needs: <cstdint>, <cmath>, "sphere_kernel.h"; <immintrin.h> for the x86 builds.

constexpr int W = MRTMP_LANES;
typedef float vf __attribute__((vector_size(W * sizeof(float))));
typedef std::int32_t vi __attribute__((vector_size(W * sizeof(float))));

inline vf Splat(float x) { return vf{} + x; }
inline vf Max0(vf x) { return x > 0 ? x : vf{}; }
inline vf Abs(vf x) { return x < 0 ? -x : x; }

inline vf Sqrt(vf x) {
#if MRTMP_LANES == 16 && defined(__AVX512F__)
  return (vf)_mm512_sqrt_ps((__m512)x);
#elif MRTMP_LANES == 8 && defined(__AVX__)
  return (vf)_mm256_sqrt_ps((__m256)x);
#else
  vf out;
  for (int l = 0; l < W; ++l) out[l] = std::sqrt(x[l]);
  return out;
#endif
}

inline std::uint32_t Mask(vi m) {
#if MRTMP_LANES == 16 && defined(__AVX512F__)
  return _mm512_movepi32_mask((__m512i)m);
#elif MRTMP_LANES == 8 && defined(__AVX__)
  return static_cast<std::uint32_t>(_mm256_movemask_ps((__m256)m));
#else
  std::uint32_t out = 0;
  for (int l = 0; l < W; ++l) out |= (m[l] != 0 ? 1u : 0u) << l;
  return out;
#endif
}

// sin and cos of every lane (Cephes' single-precision polynomials on a quarter turn).
inline void SinCos(vf x, vf& s, vf& c) {
  const vf t = x * 0.63661977236758134f;  // 2 / pi
  const vi k = __builtin_convertvector(t + (t >= 0 ? Splat(0.5f) : Splat(-0.5f)), vi);
  const vf kf = __builtin_convertvector(k, vf);
  vf r = x - kf * 1.5703125f;
  r = r - kf * 4.837512969970703125e-4f;
  r = r - kf * 7.54978995489188216e-8f;
  const vf z = r * r;
  const vf sr = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
  const vf cr =
      ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z * z -
      0.5f * z + 1.0f;
  const vi swap = (k & 1) != 0;
  vf sn = swap ? cr : sr;
  vf cs = swap ? sr : cr;
  s = (k & 2) != 0 ? -sn : sn;
  c = ((k + 1) & 2) != 0 ? -cs : cs;
}

struct VFrame {
  vf R[9];
  vf t[3];
};

// A = P * X for a constant X.
inline void Compose(const VFrame& P, const kernel::Frame& X, VFrame& A) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      A.R[3 * r + c] = P.R[3 * r] * X.R[c] + P.R[3 * r + 1] * X.R[3 + c] + P.R[3 * r + 2] * X.R[6 + c];
    A.t[r] = P.R[3 * r] * X.t[0] + P.R[3 * r + 1] * X.t[1] + P.R[3 * r + 2] * X.t[2] + P.t[r];
  }
}

inline void Constant(const kernel::Frame& X, VFrame& A) {
  for (int i = 0; i < 9; ++i) A.R[i] = Splat(X.R[i]);
  for (int i = 0; i < 3; ++i) A.t[i] = Splat(X.t[i]);
}

// Every link's pose in W, per lane.
inline void Kinematics(const kernel::Model& m, const float* q, VFrame* frames) {
  VFrame root;
  Constant(m.X_WB, root);
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const kernel::Link& L = m.links[i];
    const VFrame& P = L.parent < 0 ? root : frames[L.parent];
    VFrame& T = frames[i];
    Compose(P, L.X_PJ, T);
    if (L.type == 0) continue;
    vf v;
    for (int l = 0; l < W; ++l) v[l] = q[L.q_index * W + l];
    v = v * L.multiplier + L.offset;
    if (L.type == 2) {
      for (int r = 0; r < 3; ++r)
        T.t[r] += (T.R[3 * r] * L.axis[0] + T.R[3 * r + 1] * L.axis[1] + T.R[3 * r + 2] * L.axis[2]) * v;
      continue;
    }
    vf s, c;
    SinCos(v, s, c);
    if (L.z_axis) {
      for (int r = 0; r < 3; ++r) {
        const vf a = T.R[3 * r], b = T.R[3 * r + 1];
        T.R[3 * r] = a * c + b * s;
        T.R[3 * r + 1] = b * c - a * s;
      }
      continue;
    }
    // Rodrigues: R = I + s K + (1 - c) K^2.
    const vf u = 1.0f - c;
    vf J[9];
    for (int e = 0; e < 9; ++e) J[e] = s * L.K[e] + u * L.K2[e] + ((e % 4 == 0) ? 1.0f : 0.0f);
    for (int r = 0; r < 3; ++r) {
      const vf a = T.R[3 * r], b = T.R[3 * r + 1], d = T.R[3 * r + 2];
      for (int col = 0; col < 3; ++col) T.R[3 * r + col] = a * J[col] + b * J[3 + col] + d * J[6 + col];
    }
  }
}

inline void Place(const VFrame& T, float x, float y, float z, vf* out) {
  for (int r = 0; r < 3; ++r) out[r] = T.R[3 * r] * x + T.R[3 * r + 1] * y + T.R[3 * r + 2] * z + T.t[r];
}

// Lanes in which the sphere (c, r) touches the obstacle.
inline vi TouchesBox(const vf* c, vf r, const kernel::Box& b) {
  const vf dx = c[0] - b.c[0], dy = c[1] - b.c[1], dz = c[2] - b.c[2];
  vf d2 = vf{};
  for (int k = 0; k < 3; ++k) {
    const vf d = dx * b.Rt[3 * k] + dy * b.Rt[3 * k + 1] + dz * b.Rt[3 * k + 2];
    const vf o = Max0(Abs(d) - b.e[k]);
    d2 += o * o;
  }
  return d2 < r * r;
}

inline vi TouchesCylinder(const vf* c, vf r, const kernel::Cylinder& y) {
  const vf dx = c[0] - y.c[0], dy = c[1] - y.c[1], dz = c[2] - y.c[2];
  const vf t = dx * y.a[0] + dy * y.a[1] + dz * y.a[2];
  const vf radial = Sqrt(Max0(dx * dx + dy * dy + dz * dz - t * t));
  const vf orad = Max0(radial - y.r), oax = Max0(Abs(t) - y.h);
  return orad * orad + oax * oax < r * r;
}

inline vi TouchesBall(const vf* c, vf r, float x, float y, float z, float rb) {
  const vf dx = c[0] - x, dy = c[1] - y, dz = c[2] - z, s = r + rb;
  return dx * dx + dy * dy + dz * dz < s * s;
}

std::uint32_t Check(const kernel::Model& m, const float* q, bool first, float* scratch) {
  VFrame* frames = reinterpret_cast<VFrame*>(scratch);
  vf* centres = reinterpret_cast<vf*>(frames + m.links.size());  // 3 per sphere
  vf* bounds = centres + 3 * m.spheres.size();                     // 3 per group
  float* placed = reinterpret_cast<float*>(bounds + 3 * m.groups.size());  // per group
  Kinematics(m, q, frames);
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    const kernel::Group& G = m.groups[g];
    Place(frames[G.link], G.cx, G.cy, G.cz, bounds + 3 * g);
    placed[g] = 0;
  }
  const auto fine = [&](std::size_t g) {
    if (placed[g] != 0) return;
    const kernel::Group& G = m.groups[g];
    for (int s = G.begin; s < G.end; ++s) {
      const kernel::Sphere& S = m.spheres[s];
      Place(frames[G.link], S.x, S.y, S.z, centres + 3 * s);
    }
    placed[g] = 1;
  };
  std::uint32_t hit = 0;
  std::int32_t* stamp = reinterpret_cast<std::int32_t*>(placed + m.groups.size());  // per obstacle
  for (std::size_t o = 0; o < m.bounds.size(); ++o) stamp[o] = -1;
  const int n_boxes = static_cast<int>(m.boxes.size());
  // Each group against the obstacles near it: its bound first, its spheres where the
  // bound touches.
  for (std::size_t g = 0; g < m.groups.size(); ++g) {
    const kernel::Group& G = m.groups[g];
    const vf* gc = bounds + 3 * g;
    const vf gr = Splat(G.r);
    // The box that holds the bound in every lane.
    float lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = gc[k][0];
      hi[k] = gc[k][0];
      for (int l = 1; l < W; ++l) {
        lo[k] = std::min(lo[k], gc[k][l]);
        hi[k] = std::max(hi[k], gc[k][l]);
      }
      lo[k] -= G.r;
      hi[k] += G.r;
    }
    const auto test = [&](int o) {
      if (stamp[o] == static_cast<std::int32_t>(g)) return false;
      stamp[o] = static_cast<std::int32_t>(g);
      const kernel::Aabb& b = m.bounds[o];
      for (int k = 0; k < 3; ++k)
        if (b.lo[k] > hi[k] || b.hi[k] < lo[k]) return false;
      if (o < n_boxes) {
        const kernel::Box& B = m.boxes[o];
        if (Mask(TouchesBox(gc, gr, B)) == 0) return false;
        fine(g);
        for (int s = G.begin; s < G.end; ++s) {
          hit |= Mask(TouchesBox(centres + 3 * s, Splat(m.spheres[s].r), B));
          if (first && hit) return true;
        }
      } else {
        const kernel::Cylinder& Y = m.cylinders[o - n_boxes];
        if (Mask(TouchesCylinder(gc, gr, Y)) == 0) return false;
        fine(g);
        for (int s = G.begin; s < G.end; ++s) {
          hit |= Mask(TouchesCylinder(centres + 3 * s, Splat(m.spheres[s].r), Y));
          if (first && hit) return true;
        }
      }
      return false;
    };
    for (int o : m.large)
      if (test(o)) return hit;
    if (m.nx > 0) {
      const int x0 = std::max(0, static_cast<int>(std::floor((lo[0] - m.grid_x0) / m.cell)));
      const int x1 = std::min(m.nx - 1, static_cast<int>(std::floor((hi[0] - m.grid_x0) / m.cell)));
      const int y0 = std::max(0, static_cast<int>(std::floor((lo[1] - m.grid_y0) / m.cell)));
      const int y1 = std::min(m.ny - 1, static_cast<int>(std::floor((hi[1] - m.grid_y0) / m.cell)));
      for (int x = x0; x <= x1; ++x) {
        for (int y = y0; y <= y1; ++y) {
          const int c = x * m.ny + y;
          for (int i = m.cell_start[c]; i < m.cell_start[c + 1]; ++i)
            if (test(m.cell_items[i])) return hit;
        }
      }
    }
    for (const kernel::Cluster& k : m.clusters) {
      if (Mask(TouchesBall(gc, gr, k.cx, k.cy, k.cz, k.r)) == 0) continue;
      fine(g);
      for (int b = k.begin; b < k.end; ++b) {
        const kernel::Sphere& B = m.balls[b];
        if (Mask(TouchesBall(gc, gr, B.x, B.y, B.z, B.r)) == 0) continue;
        for (int s = G.begin; s < G.end; ++s) {
          hit |= Mask(TouchesBall(centres + 3 * s, Splat(m.spheres[s].r), B.x, B.y, B.z, B.r));
          if (first && hit) return hit;
        }
      }
    }
  }
  // The robot (and what it holds) against itself.
  for (std::size_t pair = 0; pair < m.self_pairs.size(); ++pair) {
    const auto [a, b] = m.self_pairs[pair];
    const kernel::Group& A = m.groups[a];
    const kernel::Group& B = m.groups[b];
    const float margin = m.self_margin.empty() ? 0.0f : m.self_margin[pair];
    const vf* ca = bounds + 3 * a;
    const vf* cb = bounds + 3 * b;
    {
      const vf dx = ca[0] - cb[0], dy = ca[1] - cb[1], dz = ca[2] - cb[2];
      const float s = A.r + B.r + margin;
      if (Mask(dx * dx + dy * dy + dz * dz < s * s) == 0) continue;
    }
    fine(a);
    fine(b);
    for (int i = A.begin; i < A.end; ++i) {
      const vf* p = centres + 3 * i;
      for (int j = B.begin; j < B.end; ++j) {
        const vf* o = centres + 3 * j;
        const vf dx = p[0] - o[0], dy = p[1] - o[1], dz = p[2] - o[2];
        const float s = m.spheres[i].r + m.spheres[j].r + margin;
        hit |= Mask(dx * dx + dy * dy + dz * dz < s * s);
        if (first && hit) return hit;
      }
    }
  }
  return hit;
}
