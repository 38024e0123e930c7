#include "app/cli/MeshOutput.h"

#include "app/cli/Args.h"
#include "core/common/Error.h"
#include "core/io/MeshFileWriter.h"

#include <fstream>

namespace qs::cli {

void writeMeshFile(const QuadGrid& grid, const std::string& path, bool ascii) {
    // An unknown extension is a usage error of --out (exit code 2), checked before any work.
    if (!meshFileFormatOf(path))
        throw UsageError("--out " + path + ": unknown mesh format (use .ply, .stl or .obj)");
    MeshFileWriteOptions options;
    options.ascii = ascii;
    qs::writeMeshFile(grid, path, {}, options);
}

void writeJsonFile(const std::string& path, const Json& json) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) throw FormatError(path, "", "cannot open for writing");
    f << json.dump(2) << '\n';
    if (!f) throw FormatError(path, "", "write failed (disk full?)");
}

}  // namespace qs::cli
