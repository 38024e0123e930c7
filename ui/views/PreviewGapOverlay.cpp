#include "ui/views/PreviewGapOverlay.h"

#include "core/common/Error.h"
#include "core/mesh/QuadGrid.h"

#include <vtkCellArray.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt32Array.h>

#include <algorithm>
#include <cstddef>
#include <map>
#include <utility>

namespace qs::ui {
namespace {

void setCells(vtkPolyData* poly, const std::vector<vtkTypeInt32>& conn, int perCell, bool lines) {
    auto offsets = vtkSmartPointer<vtkTypeInt32Array>::New();
    auto connectivity = vtkSmartPointer<vtkTypeInt32Array>::New();
    const vtkIdType cells = vtkIdType(conn.size()) / perCell;
    offsets->SetNumberOfValues(cells + 1);
    for (vtkIdType i = 0; i <= cells; ++i) offsets->SetValue(i, vtkTypeInt32(i * perCell));
    connectivity->SetNumberOfValues(vtkIdType(conn.size()));
    std::copy(conn.begin(), conn.end(), connectivity->GetPointer(0));
    auto cellArray = vtkSmartPointer<vtkCellArray>::New();
    cellArray->SetData(offsets, connectivity);
    if (lines)
        poly->SetLines(cellArray);
    else
        poly->SetPolys(cellArray);
}

}  // namespace

// Gap knots have no measured position: they are placed on the straight line between the valid
// knots that bracket them in their row (a gap never touches the border, so both exist), and
// every cell whose corners are valid or gap knots and that has at least one gap knot is filled.
void fillGapOverlay(const QuadGrid& grid, const std::vector<Gap>& gaps, vtkPolyData* gapFill, vtkPolyData* gapOutline) {
    if (!gapFill || !gapOutline) throw InvalidArgument("fillGapOverlay: output poly data is null");
    auto points = vtkSmartPointer<vtkPoints>::New();
    std::vector<vtkTypeInt32> quads, lines;
    for (const Gap& g : gaps) {
        if (g.closed || g.rowMax >= grid.rows() || g.colMax >= grid.cols()) continue;
        std::map<std::size_t, vtkTypeInt32> ids;  // knot index -> overlay point
        auto isGap = [&](int r, int c) { return grid.inside(r, c) && !grid.valid(r, c) && grid.gapId(r, c) == g.id; };
        auto pointId = [&](int r, int c) -> vtkTypeInt32 {
            const std::size_t i = grid.index(r, c);
            auto it = ids.find(i);
            if (it != ids.end()) return it->second;
            Eigen::Vector3f p = grid.position(r, c);
            if (!grid.valid(r, c)) {
                int a = c - 1, b = c + 1;
                while (a >= 0 && !grid.valid(r, a)) --a;
                while (b < grid.cols() && !grid.valid(r, b)) ++b;
                if (a < 0 || b >= grid.cols()) return -1;
                const float t = float(c - a) / float(b - a);
                p = (1.0f - t) * grid.position(r, a) + t * grid.position(r, b);
            }
            const auto id = vtkTypeInt32(points->InsertNextPoint(p.x(), p.y(), p.z()));
            ids.emplace(i, id);
            return id;
        };
        std::map<std::pair<vtkTypeInt32, vtkTypeInt32>, int> edges;
        for (int r = g.rowMin - 1; r <= g.rowMax; ++r) {
            for (int c = g.colMin - 1; c <= g.colMax; ++c) {
                const int rr[4] = {r, r, r + 1, r + 1}, cc[4] = {c, c + 1, c + 1, c};
                bool any = false, ok = true;
                for (int k = 0; k < 4 && ok; ++k) {
                    if (!grid.inside(rr[k], cc[k])) ok = false;
                    else if (isGap(rr[k], cc[k])) any = true;
                    else if (!grid.valid(rr[k], cc[k])) ok = false;
                }
                if (!ok || !any) continue;
                vtkTypeInt32 q[4];
                for (int k = 0; k < 4 && ok; ++k) ok = (q[k] = pointId(rr[k], cc[k])) >= 0;
                if (!ok) continue;
                quads.insert(quads.end(), q, q + 4);
                for (int k = 0; k < 4; ++k) ++edges[std::minmax(q[k], q[(k + 1) % 4])];
            }
        }
        for (const auto& [edge, count] : edges)
            if (count == 1) lines.insert(lines.end(), {edge.first, edge.second});
    }
    gapFill->SetPoints(points);
    gapOutline->SetPoints(points);
    setCells(gapFill, quads, 4, false);
    setCells(gapOutline, lines, 2, true);
    gapFill->Modified();
    gapOutline->Modified();
}

}  // namespace qs::ui
