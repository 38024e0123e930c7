#include "ui/widgets/GapListWidget.h"

#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QTreeWidget>
#include <QVBoxLayout>

#include <cmath>

namespace qs::ui {
namespace {
enum Column { MeshCol, GapCol, KnotsCol, AreaCol, CentroidCol, ColumnCount };
constexpr int kMeshRole = Qt::UserRole;
constexpr int kGapRole = Qt::UserRole + 1;
constexpr int kAreaRole = Qt::UserRole + 2;
}  // namespace

GapListWidget::GapListWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(2, 2, 2, 2);
    m_tree = new QTreeWidget(this);
    m_tree->setColumnCount(ColumnCount);
    m_tree->setHeaderLabels({tr("Mesh"), tr("Gap"), tr("Knots"), tr("Area mm²"), tr("Centre mm")});
    m_tree->setRootIsDecorated(false);
    m_tree->setSortingEnabled(true);
    m_tree->sortByColumn(AreaCol, Qt::DescendingOrder);
    m_tree->setAlternatingRowColors(true);
    m_tree->header()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_tree->setToolTip(tr("Gaps found so far; click a gap to focus the preview on it"));
    m_summary = new QLabel(this);
    m_summary->setObjectName(QStringLiteral("gapSummary"));
    m_summary->setWordWrap(true);
    auto* filter = new QHBoxLayout;
    auto* filterLabel = new QLabel(tr("Hide gaps below"), this);
    m_minArea = new QDoubleSpinBox(this);
    m_minArea->setObjectName(QStringLiteral("gapMinArea"));
    m_minArea->setRange(0.0, 1e6);
    m_minArea->setDecimals(2);
    m_minArea->setSingleStep(0.1);
    m_minArea->setSuffix(tr(" mm²"));
    m_minArea->setToolTip(tr("Gaps with a smaller area are not listed (they stay counted and highlighted in the preview)"));
    filterLabel->setBuddy(m_minArea);
    filter->addWidget(filterLabel);
    filter->addWidget(m_minArea, 1);
    layout->addLayout(filter);
    layout->addWidget(m_tree);
    layout->addWidget(m_summary);
    connect(m_minArea, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this] {
        applyFilter();
        updateSummary();
    });
    connect(m_tree, &QTreeWidget::itemClicked, this, [this](QTreeWidgetItem* item) {
        emit gapActivated(item->data(MeshCol, kMeshRole).toInt(), item->data(MeshCol, kGapRole).toInt());
    });
    connect(m_tree, &QTreeWidget::itemActivated, this, [this](QTreeWidgetItem* item) {
        emit gapActivated(item->data(MeshCol, kMeshRole).toInt(), item->data(MeshCol, kGapRole).toInt());
    });
    updateSummary();
}

void GapListWidget::setMeshGaps(int meshId, int pass, int sensor, const std::vector<Gap>& gaps) {
    std::pair<int, int> selected{-1, -1};
    if (auto* cur = m_tree->currentItem())
        selected = {cur->data(MeshCol, kMeshRole).toInt(), cur->data(MeshCol, kGapRole).toInt()};
    m_tree->setSortingEnabled(false);
    for (int i = m_tree->topLevelItemCount() - 1; i >= 0; --i)
        if (m_tree->topLevelItem(i)->data(MeshCol, kMeshRole).toInt() == meshId) delete m_tree->takeTopLevelItem(i);
    for (const Gap& g : gaps) {
        auto* item = new QTreeWidgetItem;
        item->setText(MeshCol, tr("P%1 S%2").arg(pass).arg(sensor));
        item->setData(MeshCol, kMeshRole, meshId);
        item->setData(MeshCol, kGapRole, int(g.id));
        item->setData(GapCol, Qt::DisplayRole, int(g.id));
        item->setData(KnotsCol, Qt::DisplayRole, qulonglong(g.knots));
        item->setData(AreaCol, Qt::DisplayRole, QString::number(g.areaMm2, 'f', 2));
        item->setData(AreaCol, kAreaRole, g.areaMm2);
        item->setText(CentroidCol, QStringLiteral("%1, %2, %3")
                                       .arg(g.centroidMm.x(), 0, 'f', 1)
                                       .arg(g.centroidMm.y(), 0, 'f', 1)
                                       .arg(g.centroidMm.z(), 0, 'f', 1));
        if (g.closed) item->setText(GapCol, tr("%1 (closed)").arg(g.id));
        item->setToolTip(MeshCol, tr("rows %1-%2, columns %3-%4, %5 rim knots")
                                      .arg(g.rowMin).arg(g.rowMax).arg(g.colMin).arg(g.colMax).arg(g.rimKnots));
        m_tree->addTopLevelItem(item);
        if (selected == std::pair<int, int>{meshId, int(g.id)}) m_tree->setCurrentItem(item);
    }
    m_tree->setSortingEnabled(true);
    applyFilter();
    updateSummary();
}

void GapListWidget::setMinAreaMm2(double mm2) { m_minArea->setValue(std::isfinite(mm2) && mm2 > 0.0 ? mm2 : 0.0); }

double GapListWidget::minAreaMm2() const { return m_minArea->value(); }

int GapListWidget::shownGapCount() const {
    int n = 0;
    for (int i = 0; i < m_tree->topLevelItemCount(); ++i) n += m_tree->topLevelItem(i)->isHidden() ? 0 : 1;
    return n;
}

void GapListWidget::applyFilter() {
    const double minArea = m_minArea->value();
    for (int i = 0; i < m_tree->topLevelItemCount(); ++i) {
        QTreeWidgetItem* item = m_tree->topLevelItem(i);
        item->setHidden(item->data(AreaCol, kAreaRole).toDouble() < minArea);
    }
}

void GapListWidget::clear() {
    m_tree->clear();
    updateSummary();
}

int GapListWidget::gapCount() const { return m_tree->topLevelItemCount(); }

std::pair<int, int> GapListWidget::gapAt(int row) const {
    const QTreeWidgetItem* item = m_tree->topLevelItem(row);
    if (!item) return {-1, -1};
    return {item->data(MeshCol, kMeshRole).toInt(), item->data(MeshCol, kGapRole).toInt()};
}

void GapListWidget::activateRow(int row) {
    QTreeWidgetItem* item = m_tree->topLevelItem(row);
    if (!item) return;
    m_tree->setCurrentItem(item);
    emit gapActivated(item->data(MeshCol, kMeshRole).toInt(), item->data(MeshCol, kGapRole).toInt());
}

double GapListWidget::totalAreaMm2() const {
    double sum = 0.0;
    for (int i = 0; i < m_tree->topLevelItemCount(); ++i)
        sum += m_tree->topLevelItem(i)->data(AreaCol, kAreaRole).toDouble();
    return sum;
}

void GapListWidget::updateSummary() {
    // Spelled out rather than tr("%n gap(s)"): without a translation loaded Qt prints "(s)".
    const int n = gapCount();
    const QString count = n == 1 ? tr("1 gap") : tr("%1 gaps").arg(n);
    QString text = tr("%1, %2 mm² in total").arg(count).arg(totalAreaMm2(), 0, 'f', 1);
    if (m_minArea->value() > 0.0)
        text += tr("; %1 of at least %2 mm² shown").arg(shownGapCount()).arg(m_minArea->value(), 0, 'f', 2);
    m_summary->setText(text);
}

}  // namespace qs::ui
