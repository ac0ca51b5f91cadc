// Counts global operator new calls in a test binary that links alloc_counter.cpp, to check
// that a control cycle allocates nothing.
#pragma once

namespace swath::testing {
long allocations();
}
