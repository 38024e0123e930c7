#pragma once
/// \file TaskProgressDialog.h
/// Long work off the GUI thread: runs a function on a worker (QtConcurrent) with a ProgressSink
/// whose fraction and stage this progress dialog shows, and whose cancel flag its Cancel button
/// sets (core/common/ProgressSink.h). On Cancel the dialog closes at once and `done` is called
/// with Cancelled: the window is usable again while the worker stops at its next cancel poll;
/// whatever it still produces is dropped. Deletes itself when done.

#include "core/common/ProgressSink.h"

#include <QProgressDialog>
#include <QString>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

class QTimer;

namespace qs::ui {

/// Thread-safe sink: the worker reports, the GUI polls.
class GuiProgressSink : public ProgressSink {
public:
    void progress(double fraction, const std::string& stage) override;
    bool cancelled() const override { return m_cancel.load(); }
    void cancel() { m_cancel.store(true); }
    double fraction() const { return m_fraction.load(); }
    std::string stage() const;

private:
    std::atomic<double> m_fraction{0.0};
    std::atomic<bool> m_cancel{false};
    mutable std::mutex m_mutex;
    std::string m_stage;
};

class TaskProgressDialog : public QProgressDialog {
    Q_OBJECT
public:
    enum class Outcome { Finished, Cancelled, Failed };
    /// Runs on the worker; may throw (the message goes to `done` with Failed).
    using Work = std::function<void(ProgressSink&)>;
    /// Runs on the GUI thread once: after the work, or at once on Cancel.
    using Done = std::function<void(Outcome outcome, const QString& error)>;

    /// Starts `work` and returns the dialog (not modal), shown after 300 ms of work.
    static TaskProgressDialog* run(QWidget* parent, const QString& label, Work work, Done done);

    /// What the Cancel button does.
    void cancelTask();
    const GuiProgressSink& sink() const { return *m_sink; }

private:
    TaskProgressDialog(QWidget* parent, const QString& label);
    void finish(Outcome outcome, const QString& error);

    std::shared_ptr<GuiProgressSink> m_sink = std::make_shared<GuiProgressSink>();
    QString m_label;
    Done m_done;
    QTimer* m_poll = nullptr;
    bool m_finished = false;
};

}  // namespace qs::ui
