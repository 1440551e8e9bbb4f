// The sphere checker's kernels for any CPU: one lane (single states) and eight lanes in
// whatever vector registers the baseline instruction set has.
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sphere_kernel.h"

namespace mrtmp::motion::kernel {

namespace w1 {
#define MRTMP_LANES 1
#include "sphere_kernel.inc"
#undef MRTMP_LANES
}  // namespace w1

namespace w8 {
#define MRTMP_LANES 8
#include "sphere_kernel.inc"
#undef MRTMP_LANES
}  // namespace w8

std::uint32_t CheckPortable1(const Model& m, const float* q, bool first, float* scratch) {
  return w1::Check(m, q, first, scratch);
}

std::uint32_t CheckPortable8(const Model& m, const float* q, bool first, float* scratch) {
  return w8::Check(m, q, first, scratch);
}

#if !defined(MRTMP_HAVE_X86_KERNELS)
bool BuiltAvx2() { return false; }
bool BuiltAvx512() { return false; }
std::uint32_t CheckAvx2(const Model& m, const float* q, bool first, float* scratch) {
  return w8::Check(m, q, first, scratch);
}
std::uint32_t CheckAvx512(const Model& m, const float* q, bool first, float* scratch) {
  return w8::Check(m, q, first, scratch);
}
#endif

}  // namespace mrtmp::motion::kernel
