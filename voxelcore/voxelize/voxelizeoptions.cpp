#include "voxelize/voxelizeoptions.h"

#include <QStringList>

#include <algorithm>
#include <cmath>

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

QString toString(InsideMethod m)
{
    switch (m) {
    case InsideMethod::Auto: return QStringLiteral("auto");
    case InsideMethod::Flood: return QStringLiteral("flood");
    case InsideMethod::Winding: return QStringLiteral("winding");
    case InsideMethod::Parity: return QStringLiteral("parity");
    }
    return {};
}

std::optional<InsideMethod> parseInsideMethod(const QString &s)
{
    for (InsideMethod m : {InsideMethod::Auto, InsideMethod::Flood, InsideMethod::Winding, InsideMethod::Parity})
        if (s == toString(m))
            return m;
    return std::nullopt;
}

QString toString(ColourMode m) { return m == ColourMode::Dominant ? QStringLiteral("dominant") : QStringLiteral("mean"); }

std::optional<ColourMode> parseColourMode(const QString &s)
{
    for (ColourMode m : {ColourMode::Mean, ColourMode::Dominant})
        if (s == toString(m))
            return m;
    return std::nullopt;
}

std::optional<Rgba8> parseColour(const QString &text)
{
    const QString s = text.trimmed();
    if (s.contains(QLatin1Char(','))) {
        const QStringList parts = s.split(QLatin1Char(','));
        if (parts.size() != 3 && parts.size() != 4)
            return std::nullopt;
        std::uint8_t c[4] = {0, 0, 0, 255};
        for (qsizetype i = 0; i < parts.size(); ++i) {
            bool ok = false;
            const int v = parts[i].trimmed().toInt(&ok);
            if (!ok || v < 0 || v > 255)
                return std::nullopt;
            c[i] = std::uint8_t(v);
        }
        return Rgba8{c[0], c[1], c[2], c[3]};
    }
    const QString hex = s.startsWith(QLatin1Char('#')) ? s.mid(1) : s;
    if (hex.size() != 6 && hex.size() != 8)
        return std::nullopt;
    bool ok = false;
    const std::uint32_t v = hex.toUInt(&ok, 16);
    if (!ok)
        return std::nullopt;
    if (hex.size() == 6)
        return Rgba8{std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v), 255};
    return Rgba8{std::uint8_t(v >> 24), std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
}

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

namespace voxsmith {

QString colourText(Rgba8 c)
{
    return QStringLiteral("#%1%2%3%4").arg(c.r, 2, 16, QLatin1Char('0')).arg(c.g, 2, 16, QLatin1Char('0')).arg(c.b, 2, 16, QLatin1Char('0'))
        .arg(c.a, 2, 16, QLatin1Char('0'));
}

namespace {
QString boolText(bool on) { return on ? QStringLiteral("true") : QStringLiteral("false"); }
std::optional<bool> parseBool(const QString &s)
{
    if (s == QLatin1String("true"))
        return true;
    if (s == QLatin1String("false"))
        return false;
    return std::nullopt;
}
/// Sets @p member from @p parsed, if it parsed.
template<typename T>
bool assign(T &member, const std::optional<T> &parsed)
{
    if (!parsed)
        return false;
    member = *parsed;
    return true;
}
} // namespace

QList<std::pair<QString, QString>> optionsToText(const VoxelizeOptions &o)
{
    QList<std::pair<QString, QString>> t;
    t.append({QStringLiteral("resolution"), QString::number(o.resolution)});
    if (o.voxelSize > 0.0)
        t.append({QStringLiteral("voxelSize"), QString::number(o.voxelSize, 'g', 17)});
    t.append({QStringLiteral("backend"), toString(o.backend)});
    t.append({QStringLiteral("raster"), toString(o.raster)});
    t.append({QStringLiteral("voxels"), toString(o.voxels)});
    t.append({QStringLiteral("fill"), toString(o.fill)});
    t.append({QStringLiteral("inside"), toString(o.inside)});
    if (o.fillColour)
        t.append({QStringLiteral("interior"), colourText(*o.fillColour)});
    t.append({QStringLiteral("colour"), boolText(o.colour)});
    t.append({QStringLiteral("colourMode"), toString(o.colourMode)});
    t.append({QStringLiteral("normals"), boolText(o.normals)});
    return t;
}

bool setOptionFromText(VoxelizeOptions &o, const QString &key, const QString &value)
{
    if (key == QLatin1String("resolution")) {
        bool ok = false;
        const int n = value.toInt(&ok);
        if (ok)
            o.resolution = std::clamp(n, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution);
        return ok;
    }
    if (key == QLatin1String("voxelSize")) {
        bool ok = false;
        const double size = value.toDouble(&ok);
        if (!ok || !(size > 0.0) || !std::isfinite(size))
            return false;
        o.voxelSize = size;
        return true;
    }
    if (key == QLatin1String("backend"))
        return assign(o.backend, parseBackend(value));
    if (key == QLatin1String("raster"))
        return assign(o.raster, parseRasterMode(value));
    if (key == QLatin1String("voxels"))
        return assign(o.voxels, parseVoxelMode(value));
    if (key == QLatin1String("fill"))
        return assign(o.fill, parseFillMode(value));
    if (key == QLatin1String("inside"))
        return assign(o.inside, parseInsideMethod(value));
    if (key == QLatin1String("interior")) {
        const std::optional<Rgba8> c = parseColour(value);
        if (c)
            o.fillColour = c;
        return c.has_value();
    }
    if (key == QLatin1String("colour"))
        return assign(o.colour, parseBool(value));
    if (key == QLatin1String("colourMode"))
        return assign(o.colourMode, parseColourMode(value));
    if (key == QLatin1String("normals"))
        return assign(o.normals, parseBool(value));
    return false;
}

} // namespace voxsmith
