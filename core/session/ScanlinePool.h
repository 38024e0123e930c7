#pragma once
/// \file ScanlinePool.h
/// Recycled scanline buffers for the session pipeline. The controller thread fills a pooled
/// Scanline, the journal and mesher threads see it as shared_ptr<const Scanline> (moved through
/// the queues, never copied), and when the last reference is dropped (after meshing) the
/// Scanline comes back here with its point and quality capacity, so a 2048-point line costs no
/// allocation and no first-touch page faults (about 32 KB per line otherwise, freed on another
/// thread than the one that allocated it).

#include "core/device/SensorGeometry.h"
#include "core/scan/Scanline.h"

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace qs {

class ScanlinePool : public std::enable_shared_from_this<ScanlinePool> {
public:
    /// Keeps at most `maxFree` released scanlines (the rest are deleted).
    explicit ScanlinePool(std::size_t maxFree = 64) : m_maxFree(maxFree) {}

    /// A scanline to fill: recycled (fields reset to their defaults, vectors empty with their
    /// capacity kept) or new. Released to the pool when its last shared_ptr goes, which may be
    /// after the pool is gone (it is then deleted). The pool must be owned by a shared_ptr.
    std::shared_ptr<Scanline> acquire();

    /// Released scanlines held for reuse now.
    std::size_t freeCount() const;

private:
    void giveBack(Scanline* s);
    std::size_t m_maxFree;
    mutable std::mutex m_mutex;
    std::vector<std::unique_ptr<Scanline>> m_free;
};

}  // namespace qs
