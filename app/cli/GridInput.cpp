#include "app/cli/GridInput.h"

#include "core/common/Error.h"
#include "core/io/InputLoader.h"
#include "core/mesh/MeshPass.h"

namespace qs::cli {

QuadGrid loadGrid(const std::string& input, ProgressSink* progress) {
    LoadedInput in = loadAnyInput(input);
    if (in.hasMesh) return std::move(in.mesh.grid);
    if (in.hasCloud)
        throw FormatError(input, "", std::string("a ") + in.formatName() +
                                         " is an unstructured cloud/mesh without the scan grid this command needs");
    if (in.passes.empty() || in.passes[0].lines.empty())
        throw FormatError(input, "", "the file holds no scanline to mesh");
    return meshPass(in.passes[0], MesherParams{}, progress).grid;
}

}  // namespace qs::cli
