// The journal and mesher threads of ScanSession (write-ahead journal, then one streaming mesher
// per pass x sensor, then rate-limited immutable snapshots).

#include "core/common/Error.h"
#include "core/mesh/GapClosing.h"
#include "core/common/MemoryAdvice.h"
#include "core/session/ScanSessionImpl.h"

#include <algorithm>
#include <system_error>

namespace qs {

namespace {
using Clock = std::chrono::steady_clock;

ScanPass passMetadata(int meshId, int sensor, const SensorModel& model) {
    ScanPass p;
    p.passId = meshId;
    p.sensorId = std::uint32_t(sensor);
    p.sensor = model;
    return p;
}
}  // namespace

std::unique_ptr<SessionSnapshot> SnapshotPool::take() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_free.empty()) return std::make_unique<SessionSnapshot>();
    std::unique_ptr<SessionSnapshot> s = std::move(m_free.back());
    m_free.pop_back();
    return s;
}

void SnapshotPool::giveBack(SessionSnapshot* s) {
    std::unique_ptr<SessionSnapshot> owned(s);
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_free.size() < 8) m_free.push_back(std::move(owned));  // a few in flight at most
}

void SnapshotPool::stashUpdates(std::vector<MeshRowsUpdate>& updates, std::size_t keep) {
    std::lock_guard<std::mutex> lock(m_mutex);
    while (updates.size() > keep) {
        if (m_spareUpdates.size() < 16) m_spareUpdates.push_back(std::move(updates.back()));
        updates.pop_back();
    }
}

MeshRowsUpdate& SnapshotPool::addUpdate(std::vector<MeshRowsUpdate>& updates) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_spareUpdates.empty()) return updates.emplace_back();
    updates.push_back(std::move(m_spareUpdates.back()));
    m_spareUpdates.pop_back();
    return updates.back();
}

SessionSnapshotPtr SnapshotPool::make(const std::shared_ptr<SnapshotPool>& pool, std::unique_ptr<SessionSnapshot> s) {
    std::weak_ptr<SnapshotPool> weak = pool;
    return SessionSnapshotPtr(s.release(), [weak](const SessionSnapshot* p) {
        auto* q = const_cast<SessionSnapshot*>(p);  // ours again: no reference is left
        if (auto pl = weak.lock()) pl->giveBack(q);
        else delete q;
    });
}

void ScanSession::Impl::declareMesh(int meshId, int sensor) {
    PipelineItem item;
    item.kind = PipelineItem::Kind::Declare;
    item.meshId = meshId;
    item.sensor = sensor;
    journalQueue.push(std::move(item));
}

void ScanSession::Impl::runJournal() {
    // Each wake-up takes everything queued (up to kMaxBatch items), journals its lines with one
    // writev() per batch (not one per line), and only then passes the items on: write-ahead, a
    // line is handed to the OS before the mesher sees it. Declarations are written in order
    // between the batches of lines.
    constexpr std::size_t kMaxBatch = 256;
    bool failed = false;
    std::vector<PipelineItem> batch;
    std::vector<QscanLineRef> refs;
    batch.reserve(kMaxBatch);
    refs.reserve(kMaxBatch);
    auto writeLines = [&] {
        if (refs.empty()) return;
        journal->appendBatch(refs.data(), refs.size());
        std::size_t points = 0;
        for (const QscanLineRef& r : refs) points += r.line->points.size();
        linesJournaled.fetch_add(refs.size());
        pointsJournaled.fetch_add(points);
        refs.clear();
    };
    while (auto first = journalQueue.pop()) {
        batch.clear();
        batch.push_back(std::move(*first));
        while (batch.size() < kMaxBatch) {
            auto more = journalQueue.tryPop();
            if (!more) break;
            batch.push_back(std::move(*more));
        }
        if (failed) continue;  // write-ahead: nothing reaches the mesher that is not journaled
        try {
            for (const PipelineItem& item : batch) {
                if (item.kind == PipelineItem::Kind::Line) {
                    refs.push_back({item.meshId, item.line.get()});
                } else if (item.kind == PipelineItem::Kind::Declare) {
                    writeLines();
                    journal->declarePass(passMetadata(item.meshId, item.sensor, models[std::size_t(item.sensor)]));
                }
            }
            writeLines();
        } catch (const std::exception& e) {
            failed = true;
            refs.clear();
            journalError = e.what();
            {
                std::lock_guard<std::mutex> lock(stateMutex);
                if (!stopRequest) stopRequest = StopRequested{SessionState::Faulted, std::string("journal: ") + e.what()};
                pauseRequested = false;
            }
            stateCv.notify_all();
            continue;
        }
        for (PipelineItem& item : batch) mesherQueue.push(std::move(item));
    }
    mesherQueue.close();
}

MesherParams ScanSession::Impl::mesherParamsFor(int pass) const {
    const PassPlan& p = plan.passes[std::size_t(pass)];
    MesherParams mp;
    mp.cols = p.mesher.cols;
    mp.maxGapFactor = p.mesher.maxGapFactor;
    mp.fillGapsMaxKnots = p.mesher.fillGapsKnots;
    // The rows are reserved in ensureMesh without touching them: pre-touching the whole grid
    // (tens of MB per pass at 2048 columns) stalled the mesher thread at the start of a pass long
    // enough to fill the queues.
    mp.reserveRows = 0;
    return mp;
}

LiveMesh& ScanSession::Impl::ensureMesh(int meshId, int sensor) {
    auto it = meshes.find(meshId);
    if (it != meshes.end()) return it->second;
    LiveMesh& m = meshes[meshId];
    m.meshId = meshId;
    m.sensor = sensor;
    const int pass = passOfMesh(meshId);
    m.fillGapsKnots = plan.passes[std::size_t(pass)].mesher.fillGapsKnots;
    m.mesher = std::make_unique<QuadMesher>(mesherParamsFor(pass), models[std::size_t(sensor)]);
    // Address space for the planned rows (no reallocation while scanning), not touched here
    // (see mesherParamsFor) ...
    m.mesher->reserve(plan.passes[std::size_t(pass)].captureCount(), false);
    // ... and backed by huge pages where the kernel allows it (first-touch faults per 2 MiB
    // instead of per 4 KiB; measured in bench_session, see docs/session.md).
    const QuadGrid& g = m.mesher->grid();
    adviseHugePages(g.positions().data(), g.positions().capacity() * sizeof(Eigen::Vector3f));
    adviseHugePages(g.weights().data(), g.weights().capacity() * sizeof(float));
    adviseHugePages(g.validity().data(), g.validity().capacity() * sizeof(std::uint8_t));
    adviseHugePages(g.gapIds().data(), g.gapIds().capacity() * sizeof(std::int32_t));
    // ... and faulted in by a helper thread ahead of the rows (contents untouched, so the pushes
    // may write at the same time): the pushes then take no first-touch faults, like the
    // benchmark's pre-touched grid, without stalling the mesher thread. An optimisation only: a
    // thread that cannot start leaves the faults to the pushes.
    try {
        m.prefault = std::make_unique<GridPrefault>(g);
    } catch (const std::system_error&) {
        m.prefault.reset();
    }
    const PreprocessParams& pre = plan.passes[std::size_t(pass)].preprocess;
    if (anyPreprocessStep(pre)) m.preprocessor = std::make_unique<ScanlinePreprocessor>(pre);
    return m;
}

void ScanSession::Impl::pushToMesher(LiveMesh& m, const Scanline& line) {
    if (!m.mesher) return;
    try {
        const ChangedRegion ch = m.mesher->push(line);
        if (!ch.empty()) {
            if (m.dirtyRowMin > m.dirtyRowMax) {
                m.dirtyRowMin = ch.rowMin;
                m.dirtyRowMax = ch.rowMax;
            } else {
                m.dirtyRowMin = std::min(m.dirtyRowMin, ch.rowMin);
                m.dirtyRowMax = std::max(m.dirtyRowMax, ch.rowMax);
            }
        }
    } catch (const InvalidArgument&) {
        // A line the mesher cannot use (degenerate geometry) stays in the journal; the mesh
        // simply has no row for it.
    }
    newestCaptureS = std::max(newestCaptureS, line.timestampS);
}

void ScanSession::Impl::meshLine(LiveMesh& m, std::shared_ptr<const Scanline> raw) {
    if (!m.preprocessor) {
        pushToMesher(m, *raw);
        return;
    }
    if (m.rawCur) {
        try {
            const PreprocessResult& r = m.preprocessor->process(*m.rawCur, m.rawPrev.get(), raw.get());
            accumulatePreprocessResult(m.preprocessStats, r);
            pushToMesher(m, r.line);
        } catch (const InvalidArgument&) {
            // Same policy as the mesher: the raw line stays in the journal.
        }
    }
    m.rawPrev = std::move(m.rawCur);
    m.rawCur = std::move(raw);
}

void ScanSession::Impl::flushPreprocess(LiveMesh& m) {
    if (m.preprocessor && m.rawCur) {
        try {
            const PreprocessResult& r = m.preprocessor->process(*m.rawCur, m.rawPrev.get(), nullptr);
            accumulatePreprocessResult(m.preprocessStats, r);
            pushToMesher(m, r.line);
        } catch (const InvalidArgument&) {
        }
    }
    m.rawPrev.reset();
    m.rawCur.reset();
}

void ScanSession::Impl::finishMesh(LiveMesh& m) {
    if (m.finished || !m.mesher) return;
    flushPreprocess(m);
    m.prefault.reset();  // stops the helper before the grid moves out of the mesher
    // Finishing the gap tracker changes no knot (components touching the last row are outside,
    // not gaps); closing gaps changes knots only inside each closed gap's bounding box. So the
    // final snapshot carries the rows not yet published plus those boxes, not the whole grid
    // (which doubled the rows copied per line).
    m.mesher->finish();
    m.gaps = m.mesher->takeGaps();
    m.grid = m.mesher->takeGrid();
    m.mesher.reset();
    if (m.fillGapsKnots > 0) {
        std::vector<bool> wasClosed(m.gaps.size());
        for (std::size_t k = 0; k < m.gaps.size(); ++k) wasClosed[k] = m.gaps[k].closed;
        closeGaps(m.grid, m.gaps, m.fillGapsKnots);
        for (std::size_t k = 0; k < m.gaps.size(); ++k) {
            const Gap& g = m.gaps[k];
            if (!g.closed || wasClosed[k]) continue;
            if (m.dirtyRowMin > m.dirtyRowMax) {
                m.dirtyRowMin = g.rowMin;
                m.dirtyRowMax = g.rowMax;
            } else {
                m.dirtyRowMin = std::min(m.dirtyRowMin, g.rowMin);
                m.dirtyRowMax = std::max(m.dirtyRowMax, g.rowMax);
            }
        }
    }
    m.finished = true;
    m.dirtyFinished = true;
}

void ScanSession::Impl::runMesher() {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / params.snapshotRateHz));
    auto nextPublish = Clock::now() + period;
    for (;;) {
        auto item = mesherQueue.popFor(std::max(Clock::duration::zero(), nextPublish - Clock::now()));
        if (item) {
            // Everything queued now is meshed under one lock (one wake-up per batch of lines),
            // up to the next snapshot time.
            std::lock_guard<std::mutex> lock(meshMutex);
            do {
                LiveMesh& m = ensureMesh(item->meshId, item->sensor);
                if (item->kind == PipelineItem::Kind::Line && m.mesher) {
                    meshLine(m, std::move(item->line));  // the last reference: the buffers go back to the pool
                } else if (item->kind == PipelineItem::Kind::EndOfPass) {
                    finishMesh(m);
                }
            } while (Clock::now() < nextPublish && (item = mesherQueue.tryPop()));
        } else if (mesherQueue.closed() && mesherQueue.size() == 0) {
            break;
        }
        if (Clock::now() >= nextPublish) {
            publishSnapshot(false);
            nextPublish = Clock::now() + period;
        }
    }
}

void ScanSession::Impl::publishSnapshot(bool force) {
    std::unique_ptr<SessionSnapshot> snap = snapshotPool->take();
    std::size_t used = 0;  // updates filled; a recycled snapshot keeps its vectors' capacity
    {
        std::lock_guard<std::mutex> lock(meshMutex);
        for (auto& [id, m] : meshes) {
            if (m.dirtyRowMin > m.dirtyRowMax && !m.dirtyFinished) continue;
            const QuadGrid& g = m.currentGrid();
            MeshRowsUpdate& u = snap->meshes.size() > used ? snap->meshes[used] : snapshotPool->addUpdate(snap->meshes);
            ++used;
            u.meshId = id;
            u.pass = passOfMesh(id);
            u.sensor = m.sensor;
            u.rows = g.rows();
            u.cols = g.cols();
            u.rowStart = std::max(0, m.dirtyRowMin);
            const int rowEnd = std::min(g.rows() - 1, m.dirtyRowMax);
            u.rowCount = std::max(0, rowEnd - u.rowStart + 1);
            const std::size_t a = g.index(u.rowStart, 0), b = a + std::size_t(u.rowCount) * std::size_t(g.cols());
            u.positions.assign(g.positions().begin() + std::ptrdiff_t(a), g.positions().begin() + std::ptrdiff_t(b));
            u.valid.assign(g.validity().begin() + std::ptrdiff_t(a), g.validity().begin() + std::ptrdiff_t(b));
            u.gapIds.assign(g.gapIds().begin() + std::ptrdiff_t(a), g.gapIds().begin() + std::ptrdiff_t(b));
            u.gaps = m.currentGaps();
            u.finished = m.finished;
            m.dirtyRowMin = 0;
            m.dirtyRowMax = -1;
            m.dirtyFinished = false;
        }
        snapshotPool->stashUpdates(snap->meshes, used);
        if (used == 0 && !force) {
            SnapshotPool::make(snapshotPool, std::move(snap));  // straight back to the pool
            return;
        }
        snap->sequence = ++snapshotSeq;
        snap->newestCaptureS = newestCaptureS;
    }
    snap->state = currentState();
    snap->progress = makeProgress();
    const SessionSnapshotPtr ptr = SnapshotPool::make(snapshotPool, std::move(snap));
    for (SessionObserver* o : observers) {
        o->onSnapshot(ptr);
        o->onProgress(ptr->progress);
    }
}

}  // namespace qs
