#pragma once
/// \file PlanEditorDialog.h
/// Edits the passes of a scan plan (core/session/ScanPlan.h) in a table: one row per pass with
/// rotation, sweep axis and range, mode, step or velocity and capture spacing, sensors, and the
/// mesher settings (columns, gap factor, gap filling). Rows can be added, removed, generated
/// (generateScanPlan through PlanGeneratorDialog), loaded from and saved to plan JSON. Every
/// problem (a cell that is not a number, validateScanPlan's "passes[2].step_mm: must be > 0",
/// a file's "plan.json: passes[0].sensors: ...") is shown in the dialog, never as a crash; OK
/// accepts only a valid plan. Fields without a column (fixed axes, laser) are kept per row.

#include "core/session/ScanPlan.h"

#include <QDialog>
#include <QString>

#include <optional>
#include <vector>

class QLabel;
class QLineEdit;
class QTableWidget;

namespace qs::ui {

class PlanEditorDialog : public QDialog {
    Q_OBJECT
public:
    /// Table columns, in order.
    enum Column {
        Name, Rotation, Axis, Start, End, Mode, Step, Velocity, Spacing, Sensors, MesherCols, GapFactor, FillGaps,
        ColumnCount
    };

    explicit PlanEditorDialog(const ScanPlan& plan, QWidget* parent = nullptr);

    /// Replaces the table by `plan`'s passes.
    void setPlan(const ScanPlan& plan);
    /// Reads and validates the table. nullopt when something is wrong; errorText() says what.
    std::optional<ScanPlan> plan();
    /// The last problem shown ("" when none).
    QString errorText() const;

    /// Replaces the passes by generateScanPlan(params); false (and the error shown) when the
    /// parameters are rejected.
    bool generate(const PlanGeneratorParams& params);
    /// Loads plan JSON (loadScanPlan); false with the file's error (file, key, reason) shown.
    bool loadFile(const QString& path);
    /// Saves the table as plan JSON if it is valid; false with the reason shown.
    bool saveFile(const QString& path);

    QTableWidget* table() const { return m_table; }
    /// Sets one cell's text (tests; what typing into the cell does).
    void setCell(int row, Column column, const QString& text);

public slots:
    /// Accepts only a valid plan; otherwise shows why and stays open.
    void accept() override;

private:
    void addRow(const PassPlan& pass);
    void showError(const QString& message);

    QTableWidget* m_table = nullptr;
    QLineEdit* m_name = nullptr;
    QLabel* m_error = nullptr;
    std::vector<PassPlan> m_rows;  // the fields without a column, per row
};

}  // namespace qs::ui
