#include "ui/common/GridPolyData.h"

#include "core/common/Error.h"
#include "core/mesh/FaceOrientation.h"
#include "core/mesh/QuadGrid.h"
#include "ui/common/GridNormals.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <numeric>
#include <vector>

namespace qs::ui {

void fillPolyData(const QuadGrid& grid, vtkPolyData* out) {
    if (!out) throw InvalidArgument("fillPolyData: output poly data is null");
    const vtkIdType n = vtkIdType(grid.knotCount());

    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToFloat();
    points->SetNumberOfPoints(n);
    auto valid = vtkSmartPointer<vtkUnsignedCharArray>::New();
    valid->SetName("valid");
    valid->SetNumberOfValues(n);
    auto gap = vtkSmartPointer<vtkIntArray>::New();
    gap->SetName("gap_id");
    gap->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) {
        const auto& p = grid.positions()[std::size_t(i)];
        points->SetPoint(i, p.x(), p.y(), p.z());
        valid->SetValue(i, grid.validity()[std::size_t(i)]);
        gap->SetValue(i, grid.gapIds()[std::size_t(i)]);
    }

    auto quads = vtkSmartPointer<vtkCellArray>::New();
    const FaceWinding winding = faceWinding(grid);  // towards the sensor, as the file writers
    for (int r = 0; r + 1 < grid.rows(); ++r) {
        for (int c = 0; c + 1 < grid.cols(); ++c) {
            if (!grid.valid(r, c) || !grid.valid(r, c + 1) || !grid.valid(r + 1, c) ||
                !grid.valid(r + 1, c + 1))
                continue;
            const auto k = cellQuad(std::uint32_t(grid.index(r, c)), std::uint32_t(grid.cols()), winding);
            const vtkIdType ids[4] = {vtkIdType(k[0]), vtkIdType(k[1]), vtkIdType(k[2]), vtkIdType(k[3])};
            quads->InsertNextCell(4, ids);
        }
    }
    // Point normals for smooth shading, on the side of the quads.
    auto normals = vtkSmartPointer<vtkFloatArray>::New();
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(n);
    std::vector<int> rows(std::size_t(grid.rows())), cols(std::size_t(grid.cols()));
    std::iota(rows.begin(), rows.end(), 0);
    std::iota(cols.begin(), cols.end(), 0);
    if (n > 0) fillGridNormals(grid, 0, rows, cols, 1, winding, normals->GetPointer(0));
    out->SetPoints(points);
    out->SetPolys(quads);
    out->GetPointData()->SetNormals(normals);
    out->GetPointData()->AddArray(valid);
    out->GetPointData()->AddArray(gap);
}

}  // namespace qs::ui
