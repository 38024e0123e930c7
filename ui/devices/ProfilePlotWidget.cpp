#include "ui/devices/ProfilePlotWidget.h"

#include <QPainter>

#include <algorithm>
#include <cmath>

namespace qs::ui {

namespace {
// A "nice" tick step (1, 2 or 5 x 10^k) giving about `ticks` intervals over `range`.
double tickStep(double range, int ticks) {
    const double raw = range / std::max(1, ticks);
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * mag >= raw) return m * mag;
    return 10.0 * mag;
}
}  // namespace

ProfilePlotWidget::ProfilePlotWidget(QWidget* parent) : QWidget(parent) {
    setMinimumSize(160, 100);
    setToolTip(tr("Current profile: lateral position vs depth, mm"));
}

void ProfilePlotWidget::setProfile(const LineProfile& profile) {
    m_profile = profile;
    update();
}

void ProfilePlotWidget::clear() {
    m_profile = LineProfile();
    update();
}

void ProfilePlotWidget::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(250, 250, 250));
    const QRectF plot = QRectF(rect()).adjusted(44, 8, -8, -24);
    p.setPen(Qt::gray);
    p.drawRect(plot);
    if (m_profile.points.empty()) {
        p.drawText(plot, Qt::AlignCenter, tr("no profile"));
        return;
    }
    float x0 = m_profile.points[0].lateralMm, x1 = x0, y0 = m_profile.points[0].depthMm, y1 = y0;
    for (const ProfilePoint& q : m_profile.points) {
        x0 = std::min(x0, q.lateralMm);
        x1 = std::max(x1, q.lateralMm);
        y0 = std::min(y0, q.depthMm);
        y1 = std::max(y1, q.depthMm);
    }
    // Equal scales on both axes (the shape is undistorted), with a 5 % margin.
    const double spanX = std::max(1.0, double(x1 - x0)) * 1.1, spanY = std::max(1.0, double(y1 - y0)) * 1.1;
    const double s = std::min(plot.width() / spanX, plot.height() / spanY);
    const double cx = (x0 + x1) / 2.0, cy = (y0 + y1) / 2.0;
    auto map = [&](double x, double y) { return QPointF(plot.center().x() + (x - cx) * s, plot.center().y() + (y - cy) * s); };
    // Ticks.
    p.setPen(QColor(150, 150, 150));
    const double stepX = tickStep(plot.width() / s, 5), stepY = tickStep(plot.height() / s, 4);
    const double lx = cx - plot.width() / s / 2, hx = cx + plot.width() / s / 2;
    const double ly = cy - plot.height() / s / 2, hy = cy + plot.height() / s / 2;
    for (double t = std::ceil(lx / stepX) * stepX; t <= hx; t += stepX) {
        const QPointF a = map(t, ly);
        p.drawLine(QPointF(a.x(), plot.bottom()), QPointF(a.x(), plot.bottom() + 4));
        p.drawText(QRectF(a.x() - 30, plot.bottom() + 4, 60, 16), Qt::AlignCenter, QString::number(t, 'g', 4));
    }
    for (double t = std::ceil(ly / stepY) * stepY; t <= hy; t += stepY) {
        const QPointF a = map(lx, t);
        p.drawLine(QPointF(plot.left() - 4, a.y()), QPointF(plot.left(), a.y()));
        p.drawText(QRectF(0, a.y() - 8, plot.left() - 6, 16), Qt::AlignRight | Qt::AlignVCenter, QString::number(t, 'g', 4));
    }
    p.setClipRect(plot);
    p.setPen(QPen(QColor(200, 40, 40), 2.0));
    for (const ProfilePoint& q : m_profile.points) p.drawPoint(map(q.lateralMm, q.depthMm));
    p.setClipping(false);
    p.setPen(Qt::darkGray);
    p.drawText(plot.adjusted(4, 2, -4, -2), Qt::AlignTop | Qt::AlignRight,
               tr("%1 points (lateral / depth, mm)").arg(m_profile.points.size()));
}

}  // namespace qs::ui
