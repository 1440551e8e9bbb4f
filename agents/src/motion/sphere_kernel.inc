// The batch kernel, written once for any number of lanes: included by the sphere_kernel_*
// sources inside a namespace of their own, with MRTMP_LANES set, and compiled with the
// instruction set they name. GCC's vector extensions map each vf to one register.
//
// Needs: <cstdint>, <cmath>, "sphere_kernel.h"; <immintrin.h> for the x86 builds (the
// portable one: <emmintrin.h> where SSE2 is the baseline).

constexpr int W = MRTMP_LANES;
typedef float vf __attribute__((vector_size(W * sizeof(float))));
typedef std::int32_t vi __attribute__((vector_size(W * sizeof(float))));

inline vf Splat(float x) { return vf{} + x; }
// The obstacles' bounds are compared S at a time: at least 8, even by a kernel of one lane.
constexpr int S = W < 8 ? 8 : W;
typedef float sf __attribute__((vector_size(S * sizeof(float))));
typedef std::int32_t si __attribute__((vector_size(S * sizeof(float))));

inline sf Load(const float* p) {
  sf v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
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

// The smallest and largest lane.
inline float HMin(vf x) {
#if MRTMP_LANES == 16 && defined(__AVX512F__)
  return _mm512_reduce_min_ps((__m512)x);
#elif MRTMP_LANES == 8 && defined(__AVX__)
  __m128 m = _mm_min_ps(_mm256_castps256_ps128((__m256)x), _mm256_extractf128_ps((__m256)x, 1));
  m = _mm_min_ps(m, _mm_movehl_ps(m, m));
  return _mm_cvtss_f32(_mm_min_ss(m, _mm_shuffle_ps(m, m, 1)));
#else
  float out = x[0];
  for (int l = 1; l < W; ++l) out = std::min(out, x[l]);
  return out;
#endif
}

inline float HMax(vf x) {
#if MRTMP_LANES == 16 && defined(__AVX512F__)
  return _mm512_reduce_max_ps((__m512)x);
#elif MRTMP_LANES == 8 && defined(__AVX__)
  __m128 m = _mm_max_ps(_mm256_castps256_ps128((__m256)x), _mm256_extractf128_ps((__m256)x, 1));
  m = _mm_max_ps(m, _mm_movehl_ps(m, m));
  return _mm_cvtss_f32(_mm_max_ss(m, _mm_shuffle_ps(m, m, 1)));
#else
  float out = x[0];
  for (int l = 1; l < W; ++l) out = std::max(out, x[l]);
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
  std::int32_t* near_a = reinterpret_cast<std::int32_t*>(placed + m.groups.size());  // per sphere: a self pair's survivors
  std::int32_t* near_b = near_a + m.spheres.size();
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
      lo[k] = HMin(gc[k]) - G.r;
      hi[k] = HMax(gc[k]) + G.r;
    }
    // Obstacle o's bound touches the lanes' box: its exact shape against the group's bound,
    // then against its spheres.
    const auto test = [&](int o) {
      // The obstacle's bounding ball first: a third of the exact test's work.
      const kernel::Sphere& ball = m.bound_balls[o];
      if (Mask(TouchesBall(gc, gr, ball.x, ball.y, ball.z, ball.r)) == 0) return false;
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
    // The obstacles' bounds S at a time against the lanes' box, without a branch per
    // obstacle: first the blocks' bounds, then the obstacles of the blocks that touch.
    const sf lx = sf{} + lo[0], ly = sf{} + lo[1], lz = sf{} + lo[2];
    const sf hx = sf{} + hi[0], hy = sf{} + hi[1], hz = sf{} + hi[2];
    const auto touching = [&](const float* rows, int stride, int c) {
      const si near = (Load(rows + c) <= hx) & (Load(rows + stride + c) <= hy) &
                      (Load(rows + 2 * stride + c) <= hz) & (Load(rows + 3 * stride + c) >= lx) &
                      (Load(rows + 4 * stride + c) >= ly) & (Load(rows + 5 * stride + c) >= lz);
#if MRTMP_LANES >= 8
      return Mask(near);
#elif defined(__SSE2__)
      __m128 half[2];
      __builtin_memcpy(half, &near, sizeof half);
      return static_cast<std::uint32_t>(_mm_movemask_ps(half[0]) | (_mm_movemask_ps(half[1]) << 4));
#else
      std::uint32_t bits = 0;
      for (int l = 0; l < S; ++l) bits |= (near[l] != 0 ? 1u : 0u) << l;
      return bits;
#endif
    };
    for (int bc = 0; bc < m.blocks_stride; bc += S) {
      for (std::uint32_t blocks = touching(m.blocks_soa.data(), m.blocks_stride, bc); blocks != 0;
           blocks &= blocks - 1) {
        const int first_slot = (bc + __builtin_ctz(blocks)) * kernel::kBlock;
        for (int c = first_slot; c < first_slot + kernel::kBlock; c += S) {
          for (std::uint32_t bits = touching(m.bounds_soa.data(), m.bounds_stride, c); bits != 0;
               bits &= bits - 1)
            if (test(m.bounds_order[c + __builtin_ctz(bits)])) return hit;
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
    // Only spheres that reach into the other group's bound can meet one of its spheres:
    // each is tested once against that bound, then the survivors pairwise.
    const auto reaching = [&](const kernel::Group& G, const vf* c, float r, std::int32_t* out) {
      int n = 0;
      for (int i = G.begin; i < G.end; ++i) {
        const vf* p = centres + 3 * i;
        const vf dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
        const float s = m.spheres[i].r + r + margin;
        if (Mask(dx * dx + dy * dy + dz * dz < s * s) != 0) out[n++] = i;
      }
      return n;
    };
    const int na = reaching(A, cb, B.r, near_a);
    if (na == 0) continue;
    const int nb = reaching(B, ca, A.r, near_b);
    for (int ia = 0; ia < na; ++ia) {
      const int i = near_a[ia];
      const vf* p = centres + 3 * i;
      for (int ib = 0; ib < nb; ++ib) {
        const int j = near_b[ib];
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
