#include "formats/vdbfileinfo.h"

#include <QStringList>

namespace voxsmith {

std::vector<VdbGridInfo> VdbFileInfo::shapeGrids() const
{
    std::vector<VdbGridInfo> out;
    for (const VdbGridInfo &g : grids)
        if (g.role == VdbGridInfo::Role::Shape)
            out.push_back(g);
    return out;
}

QString VdbFileInfo::defaultShapeGrid() const
{
    const std::vector<VdbGridInfo> shapes = shapeGrids();
    for (const VdbGridInfo &g : shapes)
        if (g.name == QLatin1String("density"))
            return g.name;
    return shapes.empty() ? QString() : shapes.front().name;
}

QString VdbFileInfo::whyNoShape() const
{
    if (grids.empty())
        return QStringLiteral("it holds no grids");
    QStringList named;
    for (const VdbGridInfo &g : grids)
        named << QStringLiteral("'%1' (%2)").arg(g.name, g.valueType);
    return QStringLiteral("none of its grids can give voxels: %1; Voxsmith takes voxels from float, double, integer, bool and mask grids")
        .arg(named.join(QStringLiteral(", ")));
}

} // namespace voxsmith
