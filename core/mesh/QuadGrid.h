#pragma once
/// \file QuadGrid.h
/// The regular quad mesh of one pass (Teutsch et al. 2005, section 3.3): rows are scanlines,
/// columns are equal steps of the projection angle. Every knot has a 3D position (mm, world
/// frame) or is invalid (a "dummy" knot). Storage is structure-of-arrays, 21 bytes per knot,
/// plus per-row metadata (GridRowInfo, 88 bytes per row) and the column angles.

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace qs {

/// What the mesher knew of the scanline that produced a grid row (the laser geometry is what
/// the triangulation's shadowed-edge test and later per-row processing need).
struct GridRowInfo {
    /// Scanline id (Scanline::id) of the row; -1 while the row has not been filled.
    std::int64_t lineId = -1;
    double timestampS = 0.0;
    /// Laser origin o, fan-centre direction d and laser-plane normal n of the row, world frame.
    Eigen::Vector3d laserOrigin = Eigen::Vector3d::Zero();
    Eigen::Vector3d fanDirection = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d planeNormal = Eigen::Vector3d::UnitY();
};

/// How the faces over a grid's cells are wound (see core/mesh/FaceOrientation.h). The corner
/// order of cell (r, c) is (r, c), (r, c+1), (r+1, c+1), (r+1, c) when Forward and (r, c),
/// (r+1, c), (r+1, c+1), (r, c+1) when Reversed.
enum class FaceWinding : std::uint8_t {
    Auto,      ///< not stored: decided from the rows' viewpoints (faceWinding()) when faces are made
    Forward,
    Reversed,
};

class QuadGrid {
public:
    QuadGrid() = default;
    /// A grid of rows x cols invalid knots. Throws InvalidArgument for negative sizes.
    QuadGrid(int rows, int cols);

    int rows() const noexcept { return m_rows; }
    int cols() const noexcept { return m_cols; }
    std::size_t knotCount() const noexcept { return std::size_t(m_rows) * std::size_t(m_cols); }
    bool empty() const noexcept { return knotCount() == 0; }

    /// Row-major linear index of knot (row, col); 0-based, unchecked.
    std::size_t index(int row, int col) const noexcept {
        return std::size_t(row) * std::size_t(m_cols) + std::size_t(col);
    }
    bool inside(int row, int col) const noexcept {
        return row >= 0 && col >= 0 && row < m_rows && col < m_cols;
    }

    /// Appends or removes rows at the end; new knots are invalid. Throws for a negative count.
    void resizeRows(int rows);
    /// Appends one row of invalid knots whose positions are NOT set (weights, validity and gap
    /// ids are, as in resizeRows), and returns its index. For a writer that sets every position
    /// of the new row itself (QuadMesher::push: each position written once, not zeroed first).
    int appendRowPositionsUnset();
    /// Empties the grid (0 rows, `cols` columns, no column angles) but keeps the allocated and
    /// already touched storage, so that refilling it (QuadMesher adopting this grid, meshPass
    /// with a reused MeshResult) neither allocates nor page-faults. Throws for cols < 0.
    void reset(int cols);
    /// Reserves storage for `rows` rows so that growing up to that size never reallocates nor
    /// page-faults (the memory is touched once here; streaming: keeps push() latency flat).
    /// No effect when rows <= rows(). pretouch = false only reserves (a batch run that fills every
    /// row anyway need not touch the memory twice). Throws for a negative count.
    void reserveRows(int rows, bool pretouch = true);

    /// Per-row metadata (0 <= row < rows(), unchecked).
    const GridRowInfo& rowInfo(int row) const noexcept { return m_rowInfo[std::size_t(row)]; }
    void setRowInfo(int row, const GridRowInfo& info) noexcept { m_rowInfo[std::size_t(row)] = info; }
    /// The metadata of all rows (size rows(); its capacity follows reserveRows).
    const std::vector<GridRowInfo>& rowInfos() const noexcept { return m_rowInfo; }

    /// Column projection angles: column c has theta = thetaMinRad + c * thetaStepRad (radians,
    /// in the laser plane from d towards n x d; see QuadMesher.h). Only meaningful when
    /// hasColumnAngles() (grids mapped from organized range images have none).
    void setColumnAngles(double thetaMinRad, double thetaStepRad) noexcept {
        m_thetaMinRad = thetaMinRad;
        m_thetaStepRad = thetaStepRad;
        m_hasAngles = true;
    }
    bool hasColumnAngles() const noexcept { return m_hasAngles; }
    double columnThetaRad(int col) const noexcept { return m_thetaMinRad + double(col) * m_thetaStepRad; }
    double thetaMinRad() const noexcept { return m_thetaMinRad; }
    double thetaStepRad() const noexcept { return m_thetaStepRad; }

    bool valid(int row, int col) const noexcept { return m_valid[index(row, col)] != 0; }
    const Eigen::Vector3f& position(int row, int col) const noexcept { return m_pos[index(row, col)]; }
    /// Knot weight in [0, 1]: 0 for invalid knots, 1 or the pre-processing weight otherwise.
    float weight(int row, int col) const noexcept { return m_weight[index(row, col)]; }
    /// Gap id of an invalid knot inside the scanned region (>= 0), or -1.
    std::int32_t gapId(int row, int col) const noexcept { return m_gapId[index(row, col)]; }

    void setKnot(int row, int col, const Eigen::Vector3f& p, float weight = 1.0f) noexcept {
        const std::size_t i = index(row, col);
        m_pos[i] = p;
        m_weight[i] = weight;
        m_valid[i] = 1;
    }
    void invalidate(int row, int col) noexcept {
        const std::size_t i = index(row, col);
        m_valid[i] = 0;
        m_weight[i] = 0.0f;
    }
    void setGapId(int row, int col, std::int32_t id) noexcept { m_gapId[index(row, col)] = id; }

    std::size_t validCount() const noexcept;

    /// The stored face winding: Auto (the default, and after reset()) lets every face writer
    /// decide it from the rows' viewpoints (faceWinding() in FaceOrientation.h); QuadMesher::finish()
    /// stores that decision, readers store the winding of the file's faces.
    FaceWinding storedFaceWinding() const noexcept { return m_winding; }
    void setFaceWinding(FaceWinding w) noexcept { m_winding = w; }

    /// Raw row-major arrays (size knotCount()).
    const std::vector<Eigen::Vector3f>& positions() const noexcept { return m_pos; }
    std::vector<Eigen::Vector3f>& positions() noexcept { return m_pos; }
    const std::vector<float>& weights() const noexcept { return m_weight; }
    std::vector<float>& weights() noexcept { return m_weight; }
    const std::vector<std::uint8_t>& validity() const noexcept { return m_valid; }
    std::vector<std::uint8_t>& validity() noexcept { return m_valid; }
    const std::vector<std::int32_t>& gapIds() const noexcept { return m_gapId; }
    std::vector<std::int32_t>& gapIds() noexcept { return m_gapId; }

    /// Bytes held by the knot arrays and the row metadata, by capacity (for the <= 32 bytes/knot
    /// budget: 21 bytes per knot + 88 bytes per row).
    std::size_t memoryBytes() const noexcept;

private:
    int m_rows = 0;
    int m_cols = 0;
    std::vector<Eigen::Vector3f> m_pos;
    std::vector<float> m_weight;
    std::vector<std::uint8_t> m_valid;
    std::vector<std::int32_t> m_gapId;
    std::vector<GridRowInfo> m_rowInfo;
    double m_thetaMinRad = 0.0;
    double m_thetaStepRad = 0.0;
    bool m_hasAngles = false;
    FaceWinding m_winding = FaceWinding::Auto;
};

}  // namespace qs
