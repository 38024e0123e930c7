#pragma once
/// \file ProfilePlotWidget.h
/// The current profile of a line sensor as a 2D plot: lateral position (mm, along the fan) on
/// the horizontal axis, depth (mm from the laser origin, increasing downwards as the laser sees
/// it) on the vertical axis, equal scales. Plain QWidget painting.

#include "core/device/LineProfile.h"

#include <QWidget>

namespace qs::ui {

class ProfilePlotWidget : public QWidget {
    Q_OBJECT
public:
    explicit ProfilePlotWidget(QWidget* parent = nullptr);

    void setProfile(const LineProfile& profile);
    void clear();
    /// Points of the plotted profile.
    int pointCount() const noexcept { return int(m_profile.points.size()); }
    const LineProfile& profile() const noexcept { return m_profile; }
    QSize sizeHint() const override { return {320, 200}; }

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    LineProfile m_profile;
};

}  // namespace qs::ui
