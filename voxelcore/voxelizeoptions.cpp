#include "voxelizeoptions.h"

namespace voxsmith {

QString toString(Backend b)
{
    switch (b) {
    case Backend::Auto: return QStringLiteral("auto");
    case Backend::Cpu: return QStringLiteral("cpu");
    case Backend::Gpu: return QStringLiteral("gpu");
    }
    return {};
}

QString toString(RasterMode m)
{
    switch (m) {
    case RasterMode::Best: return QStringLiteral("best");
    case RasterMode::Hardware: return QStringLiteral("hardware");
    case RasterMode::Software: return QStringLiteral("software");
    case RasterMode::None: return QStringLiteral("none");
    }
    return {};
}

QString toString(VoxelMode m) { return m == VoxelMode::Thin ? QStringLiteral("thin") : QStringLiteral("conservative"); }
QString toString(FillMode m) { return m == FillMode::Solid ? QStringLiteral("solid") : QStringLiteral("surface"); }

std::optional<Backend> parseBackend(const QString &s)
{
    for (Backend b : {Backend::Auto, Backend::Cpu, Backend::Gpu})
        if (s == toString(b))
            return b;
    return std::nullopt;
}

std::optional<RasterMode> parseRasterMode(const QString &s)
{
    for (RasterMode m : {RasterMode::Best, RasterMode::Hardware, RasterMode::Software, RasterMode::None})
        if (s == toString(m))
            return m;
    return std::nullopt;
}

std::optional<VoxelMode> parseVoxelMode(const QString &s)
{
    for (VoxelMode m : {VoxelMode::Conservative, VoxelMode::Thin})
        if (s == toString(m))
            return m;
    return std::nullopt;
}

std::optional<FillMode> parseFillMode(const QString &s)
{
    for (FillMode m : {FillMode::Surface, FillMode::Solid})
        if (s == toString(m))
            return m;
    return std::nullopt;
}

} // namespace voxsmith
