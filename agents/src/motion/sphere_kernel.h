#pragma once

// The sphere checker's batch kernel: its data, laid out flat in float for the SIMD code,
// and the entry points of the kernels built for each instruction set (one source,
// sphere_kernel.inc, compiled once per set). Internal to the motion library.

#include <cstdint>
#include <utility>
#include <vector>

namespace mrtmp::motion::kernel {

struct Frame {
  float R[9];  // row-major
  float t[3];
};

struct Link {
  int parent = -1;  // -1: the root, at X_WB
  int type = 0;     // 0 fixed, 1 revolute, 2 prismatic
  int q_index = -1;
  float multiplier = 1, offset = 0;
  bool z_axis = false;  // revolute about z: the fast path
  Frame X_PJ;
  float K[9], K2[9];  // the axis' cross-product matrix and its square (revolute)
  float axis[3];
};

struct Sphere {
  float x, y, z, r;
};

// Spheres moving with one link (a robot link's, or a held object's); `r` bounds them all
// about (cx, cy, cz), in the link frame.
struct Group {
  int link = 0;
  int begin = 0, end = 0;
  float cx = 0, cy = 0, cz = 0, r = 0;
};

struct Box {
  float c[3];
  float Rt[9];  // world to box, row-major
  float e[3];   // half sides
};

struct Cylinder {
  float c[3];
  float a[3];  // unit axis
  float r, h;  // radius, half length
};

// Spheres fixed in the world (another arm's), bounded by (cx, cy, cz, r).
struct Cluster {
  int begin = 0, end = 0;
  float cx = 0, cy = 0, cz = 0, r = 0;
};

struct Aabb {
  float lo[3], hi[3];
};

inline constexpr int kBlock = 16;  // obstacle slots per block, a multiple of every lane count

struct Model {
  int num_q = 0;
  Frame X_WB;
  std::vector<Link> links;
  std::vector<Sphere> spheres;  // of the groups, in their link frames
  std::vector<Group> groups;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Sphere> balls;  // of the clusters, in W
  std::vector<Cluster> clusters;
  std::vector<std::pair<int, int>> self_pairs;  // groups that must not touch
  // Per self pair, m added to the sum of the two radii (empty: none). The motion screen
  // grows every sphere against the obstacles, and each pair only by how far the joints
  // between its links move the two apart.
  std::vector<float> self_margin;
  // Where the obstacles are: boxes are obstacles 0..B-1, cylinders B..B+C-1, each bounded
  // in W by a box and a ball. Kernels compare a lane's worth of bounds at once: the
  // obstacles sit in slots (`bounds_order`: the obstacle in each, -1 for none), near ones together
  // and the large ones in blocks of their own; the slots' bounds are six rows (lo x, y, z, hi x, y,
  // z) of `bounds_stride` floats, empty where no obstacle is. Each block of kBlock slots is bounded
  // too, in six rows of `blocks_stride` floats (a multiple of 16).
  std::vector<Sphere> bound_balls;  // per obstacle, in W
  std::vector<int> bounds_order;
  std::vector<float> bounds_soa;
  int bounds_stride = 0;
  std::vector<float> blocks_soa;
  int blocks_stride = 0;
};

// Scratch a kernel of `lanes` lanes needs for `m`, in floats.
inline std::size_t ScratchFloats(const Model& m, int lanes) {
  return (m.links.size() * 12 + m.spheres.size() * 3 + m.groups.size() * 3) * lanes +
         m.groups.size() + 2 * m.spheres.size();
}

// Checks `lanes` states at once; q holds joint j of lane l at q[j * lanes + l]. Returns the
// mask of lanes in collision; with `first`, returns as soon as any lane is.
using BatchFn = std::uint32_t (*)(const Model& m, const float* q, bool first, float* scratch);

std::uint32_t CheckPortable1(const Model& m, const float* q, bool first, float* scratch);
std::uint32_t CheckPortable8(const Model& m, const float* q, bool first, float* scratch);
std::uint32_t CheckAvx2(const Model& m, const float* q, bool first, float* scratch);
std::uint32_t CheckAvx512(const Model& m, const float* q, bool first, float* scratch);
// Whether the build has the AVX2 and AVX-512 kernels (x86-64 only).
bool BuiltAvx2();
bool BuiltAvx512();

}  // namespace mrtmp::motion::kernel
