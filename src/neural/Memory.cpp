#include "neural/Memory.h"

#include <malloc.h>

namespace autowpt::neural {

void keepFreedMemoryWarm() {
  static const bool done = [] {
    mallopt(M_MMAP_MAX, 0);                // large blocks from the heap, not fresh mappings
    mallopt(M_TRIM_THRESHOLD, -1);         // and do not hand freed heap back to the system
    mallopt(M_TOP_PAD, 64 << 20);
    // One arena: a plan decoded on a worker thread (Python's Planner, so that Ctrl-C can end
    // the search) would otherwise allocate in a thread arena, whose freed heaps go back to the
    // system and fault in again on every plan (N = 2000: 190 000 faults, 2.3 s a plan, not 0.4).
    mallopt(M_ARENA_MAX, 1);
    return true;
  }();
  (void)done;
}

}  // namespace autowpt::neural
