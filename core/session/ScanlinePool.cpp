#include "core/session/ScanlinePool.h"

namespace qs {

std::shared_ptr<Scanline> ScanlinePool::acquire() {
    std::unique_ptr<Scanline> s;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (!m_free.empty()) {
            s = std::move(m_free.back());
            m_free.pop_back();
        }
    }
    if (!s) s = std::make_unique<Scanline>();
    std::weak_ptr<ScanlinePool> weak = weak_from_this();
    return std::shared_ptr<Scanline>(s.release(), [weak](Scanline* p) {
        if (auto pool = weak.lock()) pool->giveBack(p);
        else delete p;
    });
}

void ScanlinePool::giveBack(Scanline* s) {
    std::unique_ptr<Scanline> owned(s);
    // Back to the defaults of a new Scanline, keeping the buffers.
    std::vector<Eigen::Vector3f> points = std::move(owned->points);
    std::vector<float> quality = std::move(owned->quality);
    points.clear();
    quality.clear();
    *owned = Scanline{};
    owned->points = std::move(points);
    owned->quality = std::move(quality);
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_free.size() < m_maxFree) m_free.push_back(std::move(owned));
}

std::size_t ScanlinePool::freeCount() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_free.size();
}

}  // namespace qs
