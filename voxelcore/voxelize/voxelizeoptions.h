// What a user asks of a voxelization, shared by the CLI, the GUI and both voxelizers.
#pragma once

#include "grid/colour.h"
#include "grid/gridspec.h"

#include <QString>

#include <QList>

#include <optional>
#include <utility>

namespace voxsmith {

enum class Backend { Auto, Cpu, Gpu };
/// @brief How the GPU rasterizer finds the pixels a triangle covers.
enum class RasterMode { Best, Hardware, Software, None };
/// @brief Which voxels count as touched.
enum class VoxelMode {
    Conservative, ///< every voxel the closed triangle intersects (26-separating)
    Thin,         ///< voxels whose axis-parallel centre segments the triangle crosses (6-separating)
};
enum class FillMode { Surface, Solid };
/// @brief How a voxel's colour comes from the surface in it.
enum class ColourMode {
    Mean,     ///< the area-weighted mean
    Dominant, ///< the colour covering the most area (a weighted majority vote): no colour is invented
};
/// @brief How the solid fill decides which empty regions are inside (see SolidFill).
enum class InsideMethod {
    Auto,    ///< the exact one for the mesh's edges: winding number, parity, or winding per tile
    Flood,   ///< everything the outside cannot reach through empty voxels
    Winding, ///< the generalized winding number, per region (per tile where the outside leaks in)
    Parity,  ///< a vote of three rays' crossing parities, per region
};

/// @brief Everything that decides the result of a voxelization.
struct VoxelizeOptions
{
    int resolution = 256;        ///< voxels along the longest side of the mesh's bounding box
    Backend backend = Backend::Auto;
    RasterMode raster = RasterMode::Best;
    VoxelMode voxels = VoxelMode::Conservative;
    FillMode fill = FillMode::Surface;
    InsideMethod inside = InsideMethod::Auto;
    std::optional<Rgba8> fillColour; ///< interior colour; none: the surface's mean colour
    bool colour = true;          ///< compute surface colours
    ColourMode colourMode = ColourMode::Mean;
    bool normals = false;        ///< compute area-weighted normals
    std::optional<GridSpec> grid;///< an explicit grid instead of one fitted to the mesh
    double voxelSize = 0.0;      ///< > 0: voxels of this edge (mesh units) instead of resolution
    /// The tie rule both backends share: a voxel that a triangle touches within this many
    /// voxels is set. Whether a triangle that only touches a voxel's face, edge or corner meets
    /// it exactly depends on the last bits of its coordinates; with the margin the answer does
    /// not change when the mesh is scaled or moved. The GPU's shaders use the same 1e-4.
    static constexpr double TieMargin = 1e-4;
    /// CPU conservative mode only: grows (or, negative, shrinks) every voxel box by this many
    /// voxels. TieMargin by default; tests use other values to bracket results.
    double boxGrow = TieMargin;

    static constexpr int MinResolution = 16;
    static constexpr int MaxResolution = 4096;
};

/// @brief Time and memory spent by one voxelization, for --stats and the benchmark.
struct VoxelizeStats
{
    QString backend;             ///< "cpu" or "gpu"
    QString raster;              ///< raster mode used on the GPU, empty on the CPU
    double setupSeconds = 0;     ///< CPU: transform and binning; GPU: upload
    double voxelizeSeconds = 0;  ///< the voxelization proper (GPU: timer query where available)
    double readbackSeconds = 0;  ///< GPU only
    double buildSeconds = 0;     ///< building the sparse grid (CPU: colour and block packing)
    double totalSeconds = 0;
    std::uint64_t fragments = 0; ///< GPU fragments or CPU (triangle, voxel) tests that hit
    std::uint64_t peakGpuBytes = 0;
    int passes = 1;              ///< bricks or batches drawn
    double fillSeconds = 0;      ///< the solid fill (0 for a surface)
    QString fillMethod;          ///< which inside test the solid fill used, and why
    QString fillDetail;          ///< regions, inside tests evaluated
};

QString toString(Backend b);
QString toString(RasterMode m);
QString toString(VoxelMode m);
QString toString(FillMode m);
QString toString(InsideMethod m);
QString toString(ColourMode m);
std::optional<Backend> parseBackend(const QString &s);
std::optional<RasterMode> parseRasterMode(const QString &s);
std::optional<VoxelMode> parseVoxelMode(const QString &s);
std::optional<FillMode> parseFillMode(const QString &s);
std::optional<InsideMethod> parseInsideMethod(const QString &s);
std::optional<ColourMode> parseColourMode(const QString &s);
/// @brief "#rrggbb", "rrggbb", "#rrggbbaa" or "r,g,b[,a]" (0 to 255) as an sRGB colour.
std::optional<Rgba8> parseColour(const QString &s);
/// @brief "#rrggbbaa", which parseColour() reads back.
QString colourText(Rgba8 c);

/// @name The one text form of the options, which the settings, the file metadata, the CLI and
/// the GUI share: a (key, value) pair per option.
/// @{
/// @brief @p o as text, in a fixed order. Keys and values: resolution (a number), voxelSize
/// (a number, only when set), backend (auto, cpu, gpu), raster (best, hardware, software,
/// none), voxels (conservative, thin), fill (surface, solid), inside (auto, flood, winding,
/// parity), interior (a colour as #rrggbbaa, only when set), colour (true, false), colourMode (mean,
/// dominant), normals (true, false). The explicit grid and the test-only box growth are no
/// user choices and have no text.
QList<std::pair<QString, QString>> optionsToText(const VoxelizeOptions &o);
/// @brief Sets option @p key from @p value as optionsToText() writes it (a resolution out of
/// range is clamped to it). Returns false, leaving @p o as it was, for a key it does not know
/// or a value that key does not take.
bool setOptionFromText(VoxelizeOptions &o, const QString &key, const QString &value);
/// @}

} // namespace voxsmith
