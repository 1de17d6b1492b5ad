#pragma once
// Counts heap allocations made through operator new in the binary that links alloc_counter.cpp.

namespace mot3d::testing {
long allocation_count() noexcept;
}  // namespace mot3d::testing
