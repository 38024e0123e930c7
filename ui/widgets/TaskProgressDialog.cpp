#include "ui/widgets/TaskProgressDialog.h"

#include <QFutureWatcher>
#include <QPointer>
#include <QTimer>
#include <QtConcurrent/QtConcurrentRun>

#include <algorithm>
#include <cmath>

namespace qs::ui {

void GuiProgressSink::progress(double fraction, const std::string& stage) {
    if (std::isfinite(fraction)) m_fraction.store(std::clamp(fraction, 0.0, 1.0));
    std::lock_guard<std::mutex> lock(m_mutex);
    m_stage = stage;
}

std::string GuiProgressSink::stage() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_stage;
}

TaskProgressDialog::TaskProgressDialog(QWidget* parent, const QString& label)
    : QProgressDialog(label, tr("Cancel"), 0, 1000, parent), m_label(label) {
    setObjectName(QStringLiteral("taskProgress"));
    setWindowTitle(tr("QuadScan"));
    // Not modal: the window stays usable (gap list, preview, Stop) while the work runs.
    setWindowModality(Qt::NonModal);
    setMinimumDuration(300);
    setAutoClose(false);
    setAutoReset(false);
    setToolTip(tr("Cancel stops the computation at its next check; the window is usable at once"));
    m_poll = new QTimer(this);
    m_poll->setInterval(100);
    connect(m_poll, &QTimer::timeout, this, [this] {
        setValue(int(std::lround(m_sink->fraction() * 1000.0)));
        const std::string stage = m_sink->stage();
        setLabelText(stage.empty() ? m_label : tr("%1 (%2)").arg(m_label, QString::fromStdString(stage)));
    });
    connect(this, &QProgressDialog::canceled, this, &TaskProgressDialog::cancelTask);
}

TaskProgressDialog* TaskProgressDialog::run(QWidget* parent, const QString& label, Work work, Done done) {
    auto* dialog = new TaskProgressDialog(parent, label);
    dialog->m_done = std::move(done);
    dialog->setValue(0);
    dialog->m_poll->start();
    auto error = std::make_shared<QString>();
    auto* watcher = new QFutureWatcher<bool>(dialog);
    QPointer<TaskProgressDialog> self(dialog);
    connect(watcher, &QFutureWatcher<bool>::finished, dialog, [self, watcher, error] {
        if (!self) return;
        const bool ok = watcher->result();
        self->finish(ok ? (self->m_sink->cancelled() ? Outcome::Cancelled : Outcome::Finished) : Outcome::Failed, *error);
    });
    // The worker holds the sink and the error slot by shared_ptr: it may outlive the dialog.
    watcher->setFuture(QtConcurrent::run([work = std::move(work), sink = dialog->m_sink, error]() -> bool {
        try {
            work(*sink);
            return true;
        } catch (const std::exception& e) {
            *error = QString::fromStdString(e.what());
            return false;
        }
    }));
    return dialog;
}

void TaskProgressDialog::cancelTask() {
    m_sink->cancel();
    finish(Outcome::Cancelled, QString());
}

void TaskProgressDialog::finish(Outcome outcome, const QString& error) {
    if (m_finished) return;
    m_finished = true;
    m_poll->stop();
    hide();
    Done done = std::move(m_done);
    deleteLater();
    if (done) done(outcome, error);
}

}  // namespace qs::ui
