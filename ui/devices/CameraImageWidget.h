#pragma once
/// \file CameraImageWidget.h
/// The live camera image of a line sensor with the extracted laser line drawn over it (green
/// dots at the sub-pixel line positions). Plain QWidget painting, scaled to fit, aspect kept.

#include "core/device/CameraImage.h"

#include <QImage>
#include <QWidget>

#include <vector>

namespace qs::ui {

class CameraImageWidget : public QWidget {
    Q_OBJECT
public:
    explicit CameraImageWidget(QWidget* parent = nullptr);

    void setImage(const CameraImage& image);
    void clear();
    /// The image as received (grey, full resolution); null before the first image.
    const QImage& image() const noexcept { return m_image; }
    int linePointCount() const noexcept { return int(m_line.size()); }
    QSize sizeHint() const override { return {320, 240}; }

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    QImage m_image;
    std::vector<ImageLinePoint> m_line;
    bool m_laserOn = false;
};

}  // namespace qs::ui
