#pragma once
/// \file MemoryAdvice.h
/// Hints to the kernel about large buffers that are written once, soon after allocation
/// (the session's mesh grids, curvature fields, control nets).

#include <cstddef>

namespace qs {

/// Asks the kernel to back the 2 MiB-aligned pages inside [data, data + bytes) with
/// transparent huge pages (Linux madvise(MADV_HUGEPAGE); THP mode "madvise" or "always").
/// Call it on reserved, not yet touched storage: a 2048-column grid takes about 43 KB (11 small
/// pages) per row and a 1 M-sample curvature field 53 MB, and on this kind of virtual machine
/// each first-touch page fault costs microseconds (the 4 KB faults of a fresh curvature field
/// cost more than computing it; docs/benchmarks.md). Contents and semantics of the memory are
/// unchanged; ranges smaller than 2 MiB, other systems and kernels without THP are left alone. Returns whether the advice was given.
bool adviseHugePages(const void* data, std::size_t bytes) noexcept;

/// Faults in the pages of [data, data + bytes) writable without writing them (Linux
/// madvise(MADV_POPULATE_WRITE), kernel 5.14 and later), so that later first writes take no
/// page fault. Contents are unchanged, so it may run on one thread while another writes the
/// range (core/session/GridPrefault). Returns false where unsupported (then nothing is done).
bool prefaultWritable(const void* data, std::size_t bytes) noexcept;

}  // namespace qs
