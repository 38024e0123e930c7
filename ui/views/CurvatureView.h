#pragma once
/// \file CurvatureView.h
/// The 3D view of curvature inspection: a mesh coloured by per-knot values through a lookup
/// table over an adjustable range (clamped, or out-of-range values in grey), a colour legend
/// (vtkScalarBarActor), probe markers, and picking (vtkCellPicker) of a clicked point while probe
/// mode is on. GUI thread only; VTK stays behind the pimpl.

#include "core/mesh/QuadGrid.h"
#include "ui/common/PreviewColors.h"

#include <Eigen/Core>
#include <QImage>
#include <QPoint>
#include <QPointF>
#include <QString>
#include <QWidget>

#include <memory>
#include <optional>
#include <vector>

namespace qs::ui {

class CurvatureView : public QWidget {
    Q_OBJECT
public:
    explicit CurvatureView(QWidget* parent = nullptr);
    ~CurvatureView() override;

    /// Shows `grid` (quads over cells with four valid knots); resets the camera.
    void setGrid(const QuadGrid& grid);
    void clear();
    /// Per-knot values (size rows x cols, NaN = undefined) coloured over [lo, hi]; `clamp`:
    /// values outside take the end colours, else they are drawn in the out-of-range grey.
    void setValues(const std::vector<float>& values, double lo, double hi, bool clamp, const QString& title);
    /// Range shown by the legend.
    std::pair<double, double> legendRange() const;

    /// Principal-direction glyphs (unlit lines): at each point a segment of `lengthMm` centred on
    /// it along dir1 (kDir1Color) and one along dir2 (kDir2Color), lifted 10 % of the length
    /// off the surface on both sides (the normal may face away from the camera), so the surface
    /// hides neither. Empty points hide them.
    void setDirectionGlyphs(const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Vector3d>& dir1,
                            const std::vector<Eigen::Vector3d>& dir2, const std::vector<Eigen::Vector3d>& normals,
                            double lengthMm);
    /// Number of glyph segments shown (two per point).
    std::size_t glyphSegments() const;
    /// Glyph colours: outside the blue-to-red colour map and unlit, so a pixel has exactly them.
    static constexpr Rgb kDir1Color{255, 255, 255};  ///< along k1 (the larger principal curvature)
    static constexpr Rgb kDir2Color{255, 0, 255};  ///< along k2

    /// Probe markers at these points (mm).
    void setMarkers(const std::vector<Eigen::Vector3d>& pointsMm);
    /// When on, a left click picks a point (emits pointPicked) instead of rotating.
    void setProbeMode(bool on);
    bool probeMode() const;
    /// Picks the mesh at a frame-buffer pixel (origin top-left); nullopt when nothing is hit.
    std::optional<Eigen::Vector3d> pickAtPixel(const QPoint& pixel) const;
    QPointF projectToPixel(const Eigen::Vector3d& pointMm) const;

    void renderNow();
    QImage grabFrame();

signals:
    void pointPicked(const Eigen::Vector3d& pointMm);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace qs::ui
