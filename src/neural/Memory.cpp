#include "neural/Memory.h"

#include <malloc.h>

namespace autowpt::neural {

void keepFreedMemoryWarm() {
  static const bool done = [] {
    mallopt(M_MMAP_MAX, 0);                // large blocks from the heap, not fresh mappings
    mallopt(M_TRIM_THRESHOLD, -1);         // and do not hand freed heap back to the system
    mallopt(M_TOP_PAD, 64 << 20);
    return true;
  }();
  (void)done;
}

}  // namespace autowpt::neural
