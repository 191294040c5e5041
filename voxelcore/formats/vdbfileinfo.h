// What a .vdb file holds, as its header and grid descriptors say: what OpenVDB reading
// (openvdbreader.h) and the .vdb helper (vdbhelper.h) hand the GUI before it reads voxels.
#pragma once

#include <QMap>
#include <QString>

#include <cstdint>
#include <vector>

namespace voxsmith {

/// @brief One grid of a .vdb file, as the file describes it (no voxels are read).
struct VdbGridInfo
{
    /// @brief What the grid can be to Voxsmith.
    enum class Role {
        Shape,      ///< a float, double, integer, bool or mask grid: its voxels can be the document's
        Colour,     ///< a vector grid named Cd, color or colour: voxel colours (linear RGB)
        Normal,     ///< a vector grid named normal or N
        Attributes, ///< Voxsmith's exact attributes (VdbFormat::AttributesGrid)
        None,       ///< anything else (velocities, points, ...): ignored
    };
    QString name;
    QString valueType; ///< OpenVDB's name of the value type: float, double, bool, mask, int32, vec3s...
    QString gridClass; ///< "fog volume", "level set" or empty
    std::uint64_t activeVoxels = 0; ///< from the file's statistics; 0 when it has none
    Role role = Role::None;
};

/// @brief What a .vdb file holds, from its header and grid descriptors.
struct VdbFileInfo
{
    QMap<QString, QString> metadata; ///< the file's metadata, as text
    std::vector<VdbGridInfo> grids;

    /// @brief Whether Voxsmith saved it as a document (File > Save), not exported it.
    bool isDocument() const { return metadata.contains(QStringLiteral("voxsmith_document")); }
    /// @brief Whether it lists layers (`voxsmith_layers`: a document's, or voxsmith-cli's
    /// voxelize --layers), which open as layers.
    bool hasLayers() const { return metadata.contains(QStringLiteral("voxsmith_layers")); }
    /// @brief The grids that can give the voxels, in file order.
    std::vector<VdbGridInfo> shapeGrids() const;
    /// @brief The grid read when none is named: "density" if it can be, else the first shape grid.
    QString defaultShapeGrid() const;
    /// @brief Why no grid can give the voxels, naming each grid and its type, for the user.
    QString whyNoShape() const;
};

} // namespace voxsmith
