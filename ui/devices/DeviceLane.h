#pragma once
/// \file DeviceLane.h
/// One worker thread per device: jobs run in the order they were posted, off the GUI thread
/// (the pattern of SessionController's session lane). Results go back to the GUI thread with
/// queued calls; the destructor waits for the posted jobs.

#include <QThreadPool>

#include <functional>

namespace qs::ui {

class DeviceLane {
public:
    DeviceLane() {
        m_pool.setMaxThreadCount(1);
        m_pool.setExpiryTimeout(-1);
    }
    ~DeviceLane() { m_pool.waitForDone(); }
    DeviceLane(const DeviceLane&) = delete;
    DeviceLane& operator=(const DeviceLane&) = delete;

    void post(std::function<void()> job) { m_pool.start(std::move(job)); }
    /// Waits for every posted job (tests and shutdown only, never from GUI code paths).
    void waitForDone() { m_pool.waitForDone(); }

private:
    QThreadPool m_pool;
};

}  // namespace qs::ui
