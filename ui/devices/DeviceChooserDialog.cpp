#include "ui/devices/DeviceChooserDialog.h"

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QFutureWatcher>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>
#include <QtConcurrent/QtConcurrentRun>

namespace qs::ui {

namespace {
const char* kConfigsKey = "devices/configs";
}  // namespace

QStringList DeviceChooserDialog::savedConfigs() { return QSettings().value(QLatin1String(kConfigsKey)).toStringList(); }

DeviceChooserDialog::DeviceChooserDialog(Validator validator, QWidget* parent)
    : QDialog(parent), m_validator(std::move(validator)) {
    setWindowTitle(tr("Choose devices"));
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(new QLabel(tr("Simulated devices, or a saved device configuration (DEVICES.json):"), this));
    m_list = new QListWidget(this);
    m_list->setObjectName(QStringLiteral("deviceChoices"));
    auto* sim = new QListWidgetItem(tr("Simulated devices (stage simulator + simulated line sensors)"), m_list);
    sim->setData(Qt::UserRole, simulatedChoice());
    for (const QString& p : savedConfigs()) {
        auto* item = new QListWidgetItem(p, m_list);
        item->setData(Qt::UserRole, p);
    }
    layout->addWidget(m_list, 1);
    m_result = new QLabel(this);
    m_result->setObjectName(QStringLiteral("validation"));
    m_result->setWordWrap(true);
    m_result->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_result);

    auto* row = new QHBoxLayout();
    auto* add = new QPushButton(tr("Add..."), this);
    add->setToolTip(tr("Add a DEVICES.json to the saved list"));
    m_remove = new QPushButton(tr("Remove"), this);
    m_remove->setToolTip(tr("Remove the selected file from the saved list (the file stays)"));
    row->addWidget(add);
    row->addWidget(m_remove);
    row->addStretch(1);
    layout->addLayout(row);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    layout->addWidget(buttons);

    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(add, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Device configuration"), QString(), tr("JSON (*.json)"));
        if (!path.isEmpty()) addConfig(path);
    });
    connect(m_remove, &QPushButton::clicked, this, [this] {
        QListWidgetItem* item = m_list->currentItem();
        if (!item || item->data(Qt::UserRole).toString() == simulatedChoice()) return;
        delete item;
        save();
    });
    connect(m_list, &QListWidget::currentRowChanged, this, [this] { validateSelection(); });
    m_list->setCurrentRow(0);
    resize(620, 360);
}

void DeviceChooserDialog::setCurrentChoice(const QString& choice) {
    for (int i = 0; i < m_list->count(); ++i)
        if (m_list->item(i)->data(Qt::UserRole).toString() == choice) {
            m_list->setCurrentRow(i);
            return;
        }
    if (choice != simulatedChoice()) addConfig(choice);
}

QString DeviceChooserDialog::selectedChoice() const {
    const QListWidgetItem* item = m_list->currentItem();
    return item ? item->data(Qt::UserRole).toString() : simulatedChoice();
}

void DeviceChooserDialog::addConfig(const QString& path) {
    for (int i = 0; i < m_list->count(); ++i)
        if (m_list->item(i)->data(Qt::UserRole).toString() == path) {
            m_list->setCurrentRow(i);
            return;
        }
    auto* item = new QListWidgetItem(path, m_list);
    item->setData(Qt::UserRole, path);
    save();
    m_list->setCurrentItem(item);
}

QString DeviceChooserDialog::validationText() const { return m_result->text(); }

void DeviceChooserDialog::save() const {
    QStringList paths;
    for (int i = 0; i < m_list->count(); ++i) {
        const QString p = m_list->item(i)->data(Qt::UserRole).toString();
        if (p != simulatedChoice()) paths << p;
    }
    QSettings().setValue(QLatin1String(kConfigsKey), paths);
}

void DeviceChooserDialog::validateSelection() {
    const QString choice = selectedChoice();
    m_remove->setEnabled(choice != simulatedChoice());
    m_result->setStyleSheet(QString());
    if (choice == simulatedChoice()) {
        m_result->setText(tr("Simulated devices: always available."));
        return;
    }
    if (!m_validator) {
        m_result->setText(tr("(no validation available)"));
        return;
    }
    m_result->setText(tr("validating %1 ...").arg(choice));
    const int request = ++m_request;
    ++m_pending;
    auto* watcher = new QFutureWatcher<QString>(this);
    connect(watcher, &QFutureWatcher<QString>::finished, this, [this, watcher, request, choice] {
        --m_pending;
        watcher->deleteLater();
        if (request != m_request) return;  // the selection changed meanwhile
        const QString error = watcher->result();
        m_result->setText(error.isEmpty() ? tr("%1: valid").arg(choice) : error);
        m_result->setStyleSheet(error.isEmpty() ? QStringLiteral("color: #006000;") : QStringLiteral("color: #c00000;"));
    });
    Validator v = m_validator;
    watcher->setFuture(QtConcurrent::run([v, choice]() -> QString {
        try {
            return v(choice);
        } catch (const std::exception& e) {
            return QString::fromStdString(e.what());
        }
    }));
}

}  // namespace qs::ui
