// What the CPU the library runs on can do, for the kernels chosen at run time.
#pragma once

namespace gppc::detail {

/// Whether this build has the AVX2 kernels (x86-64, GPPC_AVX2_KERNELS) and this CPU and its
/// operating system run them. Found once.
[[nodiscard]] bool avx2Available();

}  // namespace gppc::detail
