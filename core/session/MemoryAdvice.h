#pragma once
/// \file MemoryAdvice.h
/// Hints to the kernel about large, long-lived buffers of the session.

#include <cstddef>

namespace qs {

/// Asks the kernel to back the 2 MiB-aligned pages inside [data, data + bytes) with
/// transparent huge pages (Linux madvise(MADV_HUGEPAGE); THP mode "madvise" or "always").
/// For the reserved, not yet touched, storage of a growing mesh: a 2048-column grid takes
/// about 43 KB (11 small pages) per row, and on this kind of virtual machine each first-touch
/// page fault costs microseconds, which made the grid's growth the largest cost of the mesher
/// thread. Contents and semantics of the memory are unchanged; ranges smaller than 2 MiB and
/// kernels without THP are left alone. Returns whether the advice was given.
bool adviseHugePages(const void* data, std::size_t bytes) noexcept;

}  // namespace qs
