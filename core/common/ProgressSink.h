#pragma once
/// \file ProgressSink.h
/// Progress report and cancellation for long-running algorithms. Owned by the core,
/// implemented by the CLI (progress bar on stderr) and by the GUI (progress dialog).

#include "core/common/Error.h"

#include <atomic>
#include <string>

namespace qs {

class ProgressSink {
public:
    virtual ~ProgressSink() = default;
    /// Called with fraction in [0, 1] and a short stage label ("meshing", "fitting"...).
    /// May be called from a worker thread; implementations must be thread safe.
    virtual void progress(double fraction, const std::string& stage) = 0;
    /// Polled by algorithms between work units; return true to stop early.
    virtual bool cancelled() const { return false; }
};

/// A sink that only carries a cancel flag (for tests and programmatic use).
class CancelFlag : public ProgressSink {
public:
    void progress(double, const std::string&) override {}
    bool cancelled() const override { return m_cancel.load(std::memory_order_relaxed); }
    void cancel() { m_cancel.store(true, std::memory_order_relaxed); }

private:
    std::atomic<bool> m_cancel{false};
};

/// Helpers that accept a null sink.
inline void reportProgress(ProgressSink* sink, double fraction, const std::string& stage) {
    if (sink) sink->progress(fraction, stage);
}
inline bool isCancelled(const ProgressSink* sink) { return sink && sink->cancelled(); }

/// Thrown by an algorithm that polled a raised cancel flag and has no complete result to return
/// (documented per algorithm). Callers that offer cancel catch it before std::exception and treat
/// it as "cancelled", not as a failure; nothing partial is returned.
class OperationCancelled : public Error {
public:
    explicit OperationCancelled(const std::string& message) : Error(message) {}
};

/// Throws OperationCancelled("<what>: cancelled") when the sink asks to stop (null sink: never).
inline void throwIfCancelled(const ProgressSink* sink, const char* what) {
    if (isCancelled(sink)) throw OperationCancelled(std::string(what) + ": cancelled");
}

}  // namespace qs
