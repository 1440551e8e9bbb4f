// The sphere checker's kernel of 16 lanes, compiled for AVX512 (see agents/CMakeLists.txt).
#include <immintrin.h>

#include <cmath>
#include <cstdint>

#include "sphere_kernel.h"

namespace mrtmp::motion::kernel {

namespace avx512 {
#define MRTMP_LANES 16
#include "sphere_kernel.inc"
#undef MRTMP_LANES
}  // namespace avx512

bool BuiltAvx512() { return true; }

std::uint32_t CheckAvx512(const Model& m, const float* q, bool first, float* scratch) {
  return avx512::Check(m, q, first, scratch);
}

}  // namespace mrtmp::motion::kernel
