#include "cpu_features.hpp"

namespace gppc::detail {

bool avx2Available() {
#if defined(GPPC_AVX2_KERNELS)
  // libgcc's check includes the operating system's support of the 256-bit registers.
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
#else
  return false;
#endif
}

}  // namespace gppc::detail
