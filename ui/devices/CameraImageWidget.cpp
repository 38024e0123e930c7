#include "ui/devices/CameraImageWidget.h"

#include <QPainter>

#include <cstring>

namespace qs::ui {

CameraImageWidget::CameraImageWidget(QWidget* parent) : QWidget(parent) {
    setMinimumSize(160, 120);
    setToolTip(tr("Camera image (extraction channel) with the extracted laser line in green"));
}

void CameraImageWidget::setImage(const CameraImage& image) {
    if (image.empty() || image.pixels.size() < std::size_t(image.width) * std::size_t(image.height)) {
        clear();
        return;
    }
    if (m_image.width() != image.width || m_image.height() != image.height)
        m_image = QImage(image.width, image.height, QImage::Format_Grayscale8);
    for (int v = 0; v < image.height; ++v)
        std::memcpy(m_image.scanLine(v), image.pixels.data() + std::size_t(v) * std::size_t(image.width), std::size_t(image.width));
    m_line = image.line;
    m_laserOn = image.laserOn;
    update();
}

void CameraImageWidget::clear() {
    m_image = QImage();
    m_line.clear();
    update();
}

void CameraImageWidget::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), Qt::black);
    if (m_image.isNull()) {
        p.setPen(Qt::gray);
        p.drawText(rect(), Qt::AlignCenter, tr("no camera image"));
        return;
    }
    const QSizeF scaled = QSizeF(m_image.size()).scaled(QSizeF(size()), Qt::KeepAspectRatio);
    const QRectF target(QPointF((width() - scaled.width()) / 2, (height() - scaled.height()) / 2), scaled);
    p.setRenderHint(QPainter::SmoothPixmapTransform);
    p.drawImage(target, m_image);
    const double s = scaled.width() / m_image.width();
    p.setPen(QPen(QColor(0, 255, 0), 2.0));
    // Pixel centres are at integers: +0.5 to the top-left corner frame of the painter.
    for (const ImageLinePoint& q : m_line)
        p.drawPoint(QPointF(target.left() + (q.u + 0.5) * s, target.top() + (q.v + 0.5) * s));
    p.setPen(Qt::white);
    p.drawText(target.adjusted(4, 2, -4, -2), Qt::AlignTop | Qt::AlignLeft,
               tr("%1 x %2, laser %3, line %4 px").arg(m_image.width()).arg(m_image.height())
                   .arg(m_laserOn ? tr("on") : tr("off")).arg(m_line.size()));
}

}  // namespace qs::ui
