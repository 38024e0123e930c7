#pragma once
/// \file GapListWidget.h
/// The gap list of the live preview: one row per gap of every mesh (mesh, gap id, knots, area,
/// centroid). Activating a row (click, Enter) asks the preview to focus the camera on the gap.
/// A minimum area hides the smaller gaps (e.g. the one-knot dropouts of a grazing rim) from the
/// list; they stay counted in the summary.

#include "core/mesh/Gap.h"

#include <QWidget>

#include <vector>

class QDoubleSpinBox;
class QTreeWidget;
class QLabel;

namespace qs::ui {

class GapListWidget : public QWidget {
    Q_OBJECT
public:
    explicit GapListWidget(QWidget* parent = nullptr);

    /// Replaces the entries of mesh `meshId` (pass, sensor for the label) by `gaps`; closed gaps
    /// are listed as closed. Keeps the selection when the selected gap is still there.
    void setMeshGaps(int meshId, int pass, int sensor, const std::vector<Gap>& gaps);
    void clear();

    /// Number of gap rows listed, and the (meshId, gapId) of row `row`.
    int gapCount() const;
    std::pair<int, int> gapAt(int row) const;
    /// Selects row `row` and emits gapActivated (what a click does).
    void activateRow(int row);
    /// Total gap area listed, mm^2.
    double totalAreaMm2() const;
    /// Rows with an area below `mm2` (>= 0; 0 shows every gap) are hidden; also for gaps that
    /// arrive later. Negative or non-finite values count as 0.
    void setMinAreaMm2(double mm2);
    double minAreaMm2() const;
    /// Rows shown (not hidden by the minimum area).
    int shownGapCount() const;

signals:
    void gapActivated(int meshId, int gapId);

private:
    void updateSummary();
    void applyFilter();
    QTreeWidget* m_tree = nullptr;
    QDoubleSpinBox* m_minArea = nullptr;
    QLabel* m_summary = nullptr;
};

}  // namespace qs::ui
