#pragma once
/// \file DeviceChooserDialog.h
/// "Devices > Choose...": the simulated devices or one of the saved DEVICES.json files. The
/// list of files is remembered with QSettings ("devices/configs"); a selected file is validated
/// on a worker (the app's validator: DeviceConfig's FormatError names file, key and reason) and
/// the result is shown under the list. Real devices may be chosen even when invalid: opening
/// them then shows the same error in the panel.

#include "ui/devices/DeviceService.h"

#include <QDialog>

class QLabel;
class QListWidget;
class QPushButton;

namespace qs::ui {

class DeviceChooserDialog : public QDialog {
    Q_OBJECT
public:
    using Validator = std::function<QString(const QString& path)>;
    explicit DeviceChooserDialog(Validator validator, QWidget* parent = nullptr);

    void setCurrentChoice(const QString& choice);
    /// "sim" or the selected path.
    QString selectedChoice() const;
    /// Adds a file to the list (and the saved list) and selects it.
    void addConfig(const QString& path);
    /// The validation text shown for the selection ("" while validating or for "sim").
    QString validationText() const;
    /// True while a validation runs (tests wait on it).
    bool validating() const noexcept { return m_pending > 0; }

    /// The saved DEVICES.json paths (QSettings "devices/configs").
    static QStringList savedConfigs();

private:
    void validateSelection();
    void save() const;

    Validator m_validator;
    QListWidget* m_list = nullptr;
    QLabel* m_result = nullptr;
    QPushButton* m_remove = nullptr;
    int m_pending = 0;
    int m_request = 0;
};

}  // namespace qs::ui
