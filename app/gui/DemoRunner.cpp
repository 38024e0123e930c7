#include "app/gui/DemoRunner.h"

#include "core/common/Json.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/CurvatureView.h"
#include "ui/views/PreviewView.h"
#include "ui/widgets/GapListWidget.h"
#include "ui/widgets/ProgressPanel.h"
#include "ui/widgets/ScanControls.h"
#include "ui/windows/MainWindow.h"
#include "ui/windows/SessionFileActions.h"

#include <QApplication>
#include <QDir>
#include <QFile>
#include <QPushButton>
#include <QTextStream>

#include <cstdio>

namespace qs::app {

DemoRunner::DemoRunner(ui::MainWindow& window, QString dir, QString objectDescription, double timeoutS)
    : m_window(window), m_dir(std::move(dir)), m_object(std::move(objectDescription)) {
    m_deadline.setSingleShot(true);
    m_deadline.setInterval(int(timeoutS * 1000.0));
    connect(&m_deadline, &QTimer::timeout, this,
            [this] { finish(2, QStringLiteral("the demo did not finish within the time limit")); });
    // The demo's scans are throw-away: an interrupted demo must not be offered for recovery (nor
    // listed as recent) at the next interactive start, so it leaves those settings alone.
    m_window.sessionActions()->setRememberSessions(false);
    ui::SessionController* c = m_window.controller();
    connect(c, &ui::SessionController::snapshotReceived, this, [this](const SessionSnapshotPtr& s) {
        const double frac = s->progress.scanlinesTotal ? double(s->progress.scanlinesDone) / double(s->progress.scanlinesTotal) : 0.0;
        onSnapshotProgress(frac, m_window.gapList()->gapCount());
    });
    connect(c, &ui::SessionController::sessionFinished, this,
            [this](SessionState s, const QString& reason) { onFinished(int(s), reason); });
    connect(c, &ui::SessionController::errorOccurred, this, [this](const QString& msg) { finish(1, msg); });
    connect(m_window.curvature(), &ui::CurvatureInspector::modelReady, this, &DemoRunner::onCurvatureReady);
}

void DemoRunner::start() {
    QDir().mkpath(m_dir);
    m_deadline.start();
    // Press the real Start button, as an operator would.
    QTimer::singleShot(0, this, [this] { m_window.controls()->startButton()->click(); });
}

bool DemoRunner::save(const QImage& image, const QString& name) {
    const QString path = QDir(m_dir).filePath(name);
    if (image.isNull() || !image.save(path)) {
        std::fprintf(stderr, "quadscan --demo: cannot write %s\n", qPrintable(path));
        return false;
    }
    m_shots << name;
    std::fprintf(stderr, "quadscan --demo: wrote %s\n", qPrintable(path));
    return true;
}

// Mid-scan: the first snapshot past half of the plan that already shows a gap (or, without
// gaps, the first past 60 %).
void DemoRunner::onSnapshotProgress(double fraction, int gaps) {
    if (m_midShot || m_done) return;
    if (!((fraction >= 0.5 && gaps > 0) || fraction >= 0.6)) return;
    m_midShot = true;
    save(m_window.preview()->grabFrame(), QStringLiteral("preview_midscan.png"));
}

void DemoRunner::onFinished(int state, const QString& reason) {
    m_state = QString::fromLatin1(sessionStateName(SessionState(state)));
    m_reason = reason;
    if (SessionState(state) != SessionState::Completed) {
        finish(1, QStringLiteral("the scan ended %1: %2").arg(m_state, reason));
        return;
    }
    if (!m_midShot) onSnapshotProgress(1.0, 1);
    m_window.preview()->resetCamera();
    // The final preview as the operator sees it once the view settled: the idle level of detail
    // (PreviewLod.h), which starts 400 ms after the last snapshot and refines over a few frames.
    // Waits for the frame that completes it (well under a second on an idle machine; a loaded
    // 2-core machine can take seconds); after 30 s it is saved as it is.
    ui::PreviewView* preview = m_window.preview();
    connect(preview, &ui::PreviewView::frameRendered, this, [this, preview] {
        if (preview->detailComplete()) saveFinalPreview();
    });
    QTimer::singleShot(30000, this, &DemoRunner::saveFinalPreview);
    preview->renderNow();
    // The curvature inspector computes on a worker and signals modelReady.
}

void DemoRunner::saveFinalPreview() {
    if (m_finalShot || m_done) return;
    m_finalShot = true;
    ui::PreviewView* preview = m_window.preview();
    disconnect(preview, &ui::PreviewView::frameRendered, this, nullptr);
    const QImage frame = preview->grabFrame();
    m_finalDetailComplete = preview->detailComplete();
    m_finalDrawnKnots = preview->frameStats().drawnKnots;
    save(frame, QStringLiteral("preview_final.png"));
    save(m_window.gapDock()->grab().toImage(), QStringLiteral("gap_list.png"));
    save(m_window.grab().toImage(), QStringLiteral("window_preview.png"));
    if (m_curvatureWaiting) onCurvatureReady();
}

void DemoRunner::onCurvatureReady() {
    if (m_done) return;
    if (!m_finalShot) {
        m_curvatureWaiting = true;  // shown once the final preview is saved
        return;
    }
    m_curvatureWaiting = false;
    ui::CurvatureInspector* insp = m_window.curvature();
    if (!insp->model()) {
        finish(1, QStringLiteral("curvature computation failed"));
        return;
    }
    m_window.showCurvatureTab();
    if (insp->model()->hasSurface()) insp->setSource(ui::CurvatureSource::Surface);
    insp->setQuantity(ui::CurvatureQuantity::Gaussian);
    insp->autoRange();
    QApplication::processEvents();  // lay out the now visible tab before grabbing it
    // Probe the point under the view centre, as a click would.
    const QImage frame = insp->grabView();
    if (auto pick = insp->view()->pickAtPixel(QPoint(frame.width() / 2, frame.height() / 2))) insp->probeAt(*pick);
    save(insp->grabView(), QStringLiteral("curvature_view.png"));
    save(insp->grab().toImage(), QStringLiteral("curvature.png"));
    save(m_window.grab().toImage(), QStringLiteral("window_curvature.png"));
    insp->exportProbes(QDir(m_dir).filePath(QStringLiteral("probes.csv")));
    finish(0, QString());
}

void DemoRunner::finish(int code, const QString& error) {
    if (m_done) return;
    m_done = true;
    m_deadline.stop();
    Json j = Json::object();
    j.set("object", m_object.toStdString());
    j.set("state", m_state.toStdString());
    j.set("reason", m_reason.toStdString());
    if (!error.isEmpty()) j.set("error", error.toStdString());
    Json gaps = Json::array();
    ui::PreviewView* pv = m_window.preview();
    for (int meshId : pv->meshIds()) {
        for (const Gap& g : *pv->meshGaps(meshId)) {
            Json e = Json::object();
            e.set("mesh_id", meshId);
            e.set("gap_id", int(g.id));
            e.set("knots", std::uint64_t(g.knots));
            e.set("area_mm2", g.areaMm2);
            e.set("centroid_mm", Json(Json::Array{g.centroidMm.x(), g.centroidMm.y(), g.centroidMm.z()}));
            e.set("closed", g.closed);
            gaps.push(std::move(e));
        }
    }
    j.set("gaps", std::move(gaps));
    j.set("gap_list_rows", m_window.gapList()->gapCount());
    Json final = Json::object();
    final.set("detail_complete", m_finalDetailComplete);
    final.set("drawn_knots", std::uint64_t(m_finalDrawnKnots));
    j.set("preview_final", std::move(final));
    ui::CurvatureInspector* insp = m_window.curvature();
    if (insp->model()) {
        Json cv = Json::object();
        cv.set("quantity", ui::curvatureQuantityName(insp->quantity()));
        cv.set("unit", ui::curvatureQuantityUnit(insp->quantity()));
        cv.set("source", insp->source() == ui::CurvatureSource::Surface ? "surface" : "mesh");
        const auto legend = insp->view()->legendRange();
        cv.set("legend_min", legend.first);
        cv.set("legend_max", legend.second);
        cv.set("surface", insp->model()->surfaceMessage());
        Json probes = Json::array();
        for (const auto& p : insp->probes()) {
            Json e = Json::object();
            e.set("point_mm", Json(Json::Array{p.pointMm.x(), p.pointMm.y(), p.pointMm.z()}));
            e.set("K", p.gaussian);
            e.set("H", p.mean);
            e.set("k1", p.k1);
            e.set("k2", p.k2);
            e.set("via", p.source);
            probes.push(std::move(e));
        }
        cv.set("probes", std::move(probes));
        j.set("curvature", std::move(cv));
    }
    j.set("progress", m_window.progressPanel()->text().toStdString());
    Json shots = Json::array();
    for (const QString& s : m_shots) shots.push(s.toStdString());
    j.set("screenshots", std::move(shots));
    QFile f(QDir(m_dir).filePath(QStringLiteral("demo.json")));
    if (f.open(QIODevice::WriteOnly | QIODevice::Truncate)) f.write(QByteArray::fromStdString(j.dump(2) + "\n"));
    if (!error.isEmpty()) std::fprintf(stderr, "quadscan --demo: %s\n", qPrintable(error));
    QApplication::exit(code);
}

}  // namespace qs::app
