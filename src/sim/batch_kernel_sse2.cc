// The batched plant's kernel for sse2 (sim/batch_kernel.h); src/sim/CMakeLists.txt gives this file
// its instruction set's -m flags. Nothing else in the library is compiled with them.
#define ROVBENCH_BATCH_KERNEL_DEFINITIONS
#include "batch_kernel.h"

namespace rovbench::batch_detail {
template void StepKernel::operator()<xsimd::sse2>(xsimd::sse2, const View*, double, double, int) const;
template void LoopKernel::operator()<xsimd::sse2>(xsimd::sse2, const LoopView*, const SampleIn*) const;
}  // namespace rovbench::batch_detail
