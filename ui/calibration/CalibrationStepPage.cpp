#include "ui/calibration/CalibrationStepPage.h"

#include <QCheckBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>

#include <atomic>
#include <exception>
#include <memory>

namespace qs::ui {

// Progress from the worker to the page's bar, by queued calls; the page waits for the worker
// before it goes away, so `page` is valid whenever progress() runs.
class CalibrationStepPage::Progress : public ProgressSink {
public:
    explicit Progress(CalibrationStepPage* page) : m_page(page) {}
    void progress(double fraction, const std::string& stage) override {
        QProgressBar* bar = m_page->m_bar;
        const QString label = QString::fromStdString(stage);
        QMetaObject::invokeMethod(
            bar, [bar, fraction, label] {
                bar->setValue(int(fraction * 1000.0 + 0.5));
                bar->setFormat(label.isEmpty() ? QStringLiteral("%p%") : label + QStringLiteral(" %p%"));
            },
            Qt::QueuedConnection);
    }
    bool cancelled() const override { return m_cancel.load(); }
    void cancel() { m_cancel = true; }

private:
    CalibrationStepPage* m_page;
    std::atomic<bool> m_cancel{false};
};

namespace {
QStringList items(const QListWidget* list) {
    QStringList out;
    for (int i = 0; i < list->count(); ++i) out << list->item(i)->text();
    return out;
}
std::vector<std::string> toStd(const QStringList& l) {
    std::vector<std::string> v;
    for (const QString& s : l) v.push_back(s.toStdString());
    return v;
}
QListWidget* imageList(QWidget* parent, const QString& name) {
    auto* l = new QListWidget(parent);
    l->setObjectName(name);
    l->setMaximumHeight(110);
    l->setSelectionMode(QAbstractItemView::ExtendedSelection);
    return l;
}
/// Runs a calibration service call on the worker; an exception becomes a failed outcome with its
/// message (the page shows it), so the worker never throws into QtConcurrent.
template <class Outcome, class Call>
std::shared_ptr<Outcome> outcomeOf(Call&& call) {
    auto out = std::make_shared<Outcome>();
    try {
        *out = call();
    } catch (const std::exception& e) {
        out->ok = false;
        out->message = e.what();
    }
    return out;
}
}  // namespace

CalibrationStepPage::CalibrationStepPage(CalibrationStepKind kind, std::shared_ptr<CalibrationService> service, QWidget* parent)
    : QWizardPage(parent), m_kind(kind), m_service(std::move(service)) {
    m_progressSink = std::make_shared<Progress>(this);
    setTitle(m_service->title ? QString::fromStdString(m_service->title(kind)) : QString());
    auto* layout = new QVBoxLayout(this);
    auto* instructions = new QLabel(m_service->instructions ? QString::fromStdString(m_service->instructions(kind)) : QString(), this);
    instructions->setWordWrap(true);
    layout->addWidget(instructions);

    auto addButtons = [this](QVBoxLayout* into, QListWidget* list, const QString& what) {
        auto* row = new QHBoxLayout();
        auto* add = new QPushButton(tr("Add %1...").arg(what), this);
        auto* clear = new QPushButton(tr("Clear"), this);
        row->addWidget(add);
        row->addWidget(clear);
        row->addStretch(1);
        into->addLayout(row);
        connect(add, &QPushButton::clicked, this, [this, list] {
            const QStringList files = QFileDialog::getOpenFileNames(this, tr("Calibration images"), QString(),
                                                                    tr("Images (*.png *.jpg *.jpeg *.bmp)"));
            list->addItems(files);
        });
        connect(clear, &QPushButton::clicked, list, &QListWidget::clear);
    };
    if (kind == CalibrationStepKind::CameraIntrinsics) {
        layout->addWidget(new QLabel(tr("Chessboard images:"), this));
        m_images = imageList(this, QStringLiteral("boardImages"));
        layout->addWidget(m_images);
        addButtons(layout, m_images, tr("images"));
    } else if (kind == CalibrationStepKind::LaserPlane) {
        layout->addWidget(new QLabel(tr("Laser-on images (one per board pose):"), this));
        m_images = imageList(this, QStringLiteral("laserOnImages"));
        layout->addWidget(m_images);
        addButtons(layout, m_images, tr("laser-on images"));
        layout->addWidget(new QLabel(tr("Laser-off images (same poses, same order):"), this));
        m_offImages = imageList(this, QStringLiteral("laserOffImages"));
        layout->addWidget(m_offImages);
        addButtons(layout, m_offImages, tr("laser-off images"));
        auto* form = new QFormLayout();
        auto* roiRow = new QHBoxLayout();
        const char* names[4] = {"x", "y", "width", "height"};
        for (int i = 0; i < 4; ++i) {
            m_roi[i] = new QSpinBox(this);
            m_roi[i]->setRange(0, 16384);
            m_roi[i]->setPrefix(QStringLiteral("%1 ").arg(QLatin1String(names[i])));
            roiRow->addWidget(m_roi[i]);
        }
        form->addRow(tr("Stripe region, px (0 size = whole image)"), roiRow);
        m_perRow = new QCheckBox(tr("stripe runs vertically (one point per image row)"), this);
        form->addRow(QString(), m_perRow);
        layout->addLayout(form);
    }
    const std::string captureText = m_service->capture && m_service->captureLabel ? m_service->captureLabel(kind) : std::string();
    if (!captureText.empty() && m_images) {
        m_capture = new QPushButton(QString::fromStdString(captureText), this);
        m_capture->setObjectName(QStringLiteral("captureImages"));
        m_capture->setToolTip(tr("Take this step's images from the connected camera; they are added to the lists above"));
        layout->addWidget(m_capture, 0, Qt::AlignLeft);
        connect(m_capture, &QPushButton::clicked, this, &CalibrationStepPage::captureImages);
    }
    auto* runRow = new QHBoxLayout();
    m_run = new QPushButton(tr("Run step"), this);
    m_run->setObjectName(QStringLiteral("runStep"));
    m_run->setToolTip(tr("Run this calibration step on a worker; its quality figures appear below"));
    m_bar = new QProgressBar(this);
    m_bar->setRange(0, 1000);
    m_bar->setValue(0);
    runRow->addWidget(m_run);
    runRow->addWidget(m_bar, 1);
    layout->addLayout(runRow);
    m_table = new QTableWidget(0, 4, this);
    m_table->setObjectName(QStringLiteral("figures"));
    m_table->setHorizontalHeaderLabels({tr("Figure"), tr("Value"), tr("Threshold"), tr("Result")});
    m_table->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
    m_table->verticalHeader()->hide();
    m_table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_table->setMinimumHeight(200);  // room for the figures vs simulator truth (up to 10 rows)
    layout->addWidget(m_table, 1);
    m_message = new QLabel(this);
    m_message->setObjectName(QStringLiteral("stepMessage"));
    m_message->setWordWrap(true);
    m_message->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_message);
    connect(m_run, &QPushButton::clicked, this, &CalibrationStepPage::runStep);
    setInputs(m_service->defaults);
}

CalibrationStepPage::~CalibrationStepPage() {
    m_progressSink->cancel();
    m_future.waitForFinished();
    m_captureFuture.waitForFinished();
}

int CalibrationStepPage::imageCount() const { return m_images ? m_images->count() : 0; }

void CalibrationStepPage::captureImages() {
    if (m_running || m_capturing || !m_service->capture) return;
    m_capturing = true;
    m_run->setEnabled(false);
    if (m_capture) m_capture->setEnabled(false);
    m_bar->setValue(0);
    m_message->setText(tr("capturing..."));
    m_message->setStyleSheet(QString());
    emit completeChanged();
    auto service = m_service;
    auto sink = m_progressSink;
    const CalibrationStepKind kind = m_kind;
    m_captureFuture = QtConcurrent::run([this, service, sink, kind] {
        auto out = outcomeOf<CalibrationCaptureOutcome>([&] { return service->capture(kind, sink.get()); });
        QMetaObject::invokeMethod(
            this, [this, out] {
                m_captureOutcome = *out;
                m_capturing = false;
                m_run->setEnabled(true);
                if (m_capture) m_capture->setEnabled(true);
                if (out->ok) {
                    CalibrationInputs in = inputs();
                    auto merge = [&](std::vector<std::string>& into, const std::vector<std::string>& add) {
                        if (out->replace) into.clear();
                        into.insert(into.end(), add.begin(), add.end());
                    };
                    merge(in.boardImages, out->inputs.boardImages);
                    merge(in.laserOnImages, out->inputs.laserOnImages);
                    merge(in.laserOffImages, out->inputs.laserOffImages);
                    if (out->replace && m_kind == CalibrationStepKind::LaserPlane) {
                        in.roiX = out->inputs.roiX;
                        in.roiY = out->inputs.roiY;
                        in.roiWidth = out->inputs.roiWidth;
                        in.roiHeight = out->inputs.roiHeight;
                        in.stripePerRow = out->inputs.stripePerRow;
                    }
                    setInputs(in);
                    m_bar->setValue(1000);
                }
                m_message->setText(QString::fromStdString(out->message));
                m_message->setStyleSheet(out->ok ? QString() : QStringLiteral("color: #c00000;"));
                emit completeChanged();
                emit captureFinished(out->ok);
            },
            Qt::QueuedConnection);
    });
}

CalibrationInputs CalibrationStepPage::inputs() const {
    CalibrationInputs in = m_service->defaults;
    if (m_kind == CalibrationStepKind::CameraIntrinsics) in.boardImages = toStd(items(m_images));
    if (m_kind == CalibrationStepKind::LaserPlane) {
        in.laserOnImages = toStd(items(m_images));
        in.laserOffImages = toStd(items(m_offImages));
        in.roiX = m_roi[0]->value();
        in.roiY = m_roi[1]->value();
        in.roiWidth = m_roi[2]->value();
        in.roiHeight = m_roi[3]->value();
        in.stripePerRow = m_perRow->isChecked();
    }
    return in;
}

void CalibrationStepPage::setInputs(const CalibrationInputs& in) {
    auto fill = [](QListWidget* l, const std::vector<std::string>& v) {
        l->clear();
        for (const auto& s : v) l->addItem(QString::fromStdString(s));
    };
    if (m_kind == CalibrationStepKind::CameraIntrinsics) fill(m_images, in.boardImages);
    if (m_kind == CalibrationStepKind::LaserPlane) {
        fill(m_images, in.laserOnImages);
        fill(m_offImages, in.laserOffImages);
        m_roi[0]->setValue(in.roiX);
        m_roi[1]->setValue(in.roiY);
        m_roi[2]->setValue(in.roiWidth);
        m_roi[3]->setValue(in.roiHeight);
        m_perRow->setChecked(in.stripePerRow);
    }
}

bool CalibrationStepPage::isComplete() const { return !m_running && !m_capturing && m_outcome.passed(); }

void CalibrationStepPage::runStep() {
    if (m_running || m_capturing || !m_service->run) return;
    m_running = true;
    m_run->setEnabled(false);
    if (m_capture) m_capture->setEnabled(false);
    m_bar->setValue(0);
    m_message->setText(tr("running..."));
    emit completeChanged();
    const CalibrationInputs in = inputs();
    auto service = m_service;
    auto sink = m_progressSink;
    const CalibrationStepKind kind = m_kind;
    m_future = QtConcurrent::run([this, service, sink, kind, in] {
        auto out = outcomeOf<CalibrationStepOutcome>([&] { return service->run(kind, in, sink.get()); });
        QMetaObject::invokeMethod(
            this, [this, out] {
                m_outcome = *out;
                m_running = false;
                m_run->setEnabled(true);
                if (m_capture) m_capture->setEnabled(true);
                showOutcome();
                emit completeChanged();
                emit stepFinished(m_outcome.passed());
            },
            Qt::QueuedConnection);
    });
}

void CalibrationStepPage::showOutcome() {
    m_table->setRowCount(int(m_outcome.figures.size()));
    for (int r = 0; r < int(m_outcome.figures.size()); ++r) {
        const CalibrationFigureCheck& f = m_outcome.figures[std::size_t(r)];
        m_table->setItem(r, 0, new QTableWidgetItem(QString::fromStdString(f.name)));
        m_table->setItem(r, 1, new QTableWidgetItem(QStringLiteral("%1 %2").arg(f.value, 0, 'g', 4).arg(QString::fromStdString(f.unit))));
        m_table->setItem(r, 2, new QTableWidgetItem(QString::fromStdString(f.rule)));
        auto* verdict = new QTableWidgetItem(f.rule.empty() ? QString() : (f.pass ? tr("PASS") : tr("FAIL")));
        if (!f.rule.empty()) verdict->setForeground(f.pass ? QColor(0, 120, 0) : QColor(200, 0, 0));
        m_table->setItem(r, 3, verdict);
    }
    const QString verdict = m_outcome.passed() ? tr("Step passed.") : (m_outcome.ok ? tr("Step FAILED its thresholds.") : tr("Step failed."));
    m_message->setText(verdict + QLatin1Char(' ') + QString::fromStdString(m_outcome.message));
    m_message->setStyleSheet(m_outcome.passed() ? QStringLiteral("color: #006000;") : QStringLiteral("color: #c00000;"));
    m_bar->setValue(m_outcome.ok ? 1000 : m_bar->value());
}

}  // namespace qs::ui
