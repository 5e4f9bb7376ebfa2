#include "lincov_mc/core/allocator.hpp"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace lincov_mc::core {

void keep_freed_memory() {
#if defined(__GLIBC__)
  // Blocks below 32 MiB (glibc's largest allowed) from the heap, not from their own mmap()
  // (setting the trim threshold turns glibc's adaptive mmap threshold off, so it is set too);
  // trim the heap top only beyond 512 MiB free; grow it 16 MiB at a time.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 16 << 20);
#endif
}

}  // namespace lincov_mc::core
