// The sphere checker's kernel of 8 lanes, compiled for AVX2 (see agents/CMakeLists.txt).
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "sphere_kernel.h"

namespace mrtmp::motion::kernel {

namespace avx2 {
#define MRTMP_LANES 8
#include "sphere_kernel.inc"
#undef MRTMP_LANES
}  // namespace avx2

bool BuiltAvx2() { return true; }

std::uint32_t CheckAvx2(const Model& m, const float* q, bool first, float* scratch) {
  return avx2::Check(m, q, first, scratch);
}

}  // namespace mrtmp::motion::kernel
