// The editor's state next to the document: current tool, brush, colour and tool options.
#pragma once

#include "grid/colour.h"

#include <QList>
#include <QObject>
#include <QString>

namespace voxsmith {

/// @brief What the tools do with the next click or stroke. Views read it and never keep
/// copies; the tool options bar and the palette dock change it. One instance per window.
class EditorState : public QObject
{
    Q_OBJECT
public:
    enum class Shape { Cube, Sphere };
    Q_ENUM(Shape)
    /// @brief What the box and the fill do to the voxels they cover.
    enum class Mode { Add, Erase, Paint };
    Q_ENUM(Mode)

    static constexpr int MaxBrush = 64;
    static constexpr int MaxRecent = 12;

    explicit EditorState(QObject *parent = nullptr) : QObject(parent) {}

    /// @brief The current tool's id ("select", "pencil": ToolInfo::id); the ToolBox follows it.
    const QString &tool() const { return m_tool; }
    void setTool(const QString &id);

    /// @brief Brush edge in voxels, 1 to MaxBrush.
    int brushSize() const { return m_brushSize; }
    void setBrushSize(int n);
    Shape brushShape() const { return m_shape; }
    void setBrushShape(Shape s);
    /// @brief Mirror planes through the grid's centre: bit 0 X, bit 1 Y, bit 2 Z.
    int mirror() const { return m_mirror; }
    void setMirror(int axes);

    Rgba8 colour() const { return m_colour; }
    /// @brief Makes @p c the current colour and puts it first among the recent colours.
    void setColour(Rgba8 c);
    const QList<Rgba8> &recentColours() const { return m_recent; }

    Mode boxMode() const { return m_boxMode; }
    void setBoxMode(Mode m);
    /// @brief Layers a box dragged in a slice covers, from the slice upwards.
    int boxDepth() const { return m_boxDepth; }
    void setBoxDepth(int n);

    Mode fillMode() const { return m_fillMode; } ///< Paint or Erase
    void setFillMode(Mode m);
    /// @brief 6: faces only; 26: faces, edges and corners.
    int fillConnectivity() const { return m_connectivity; }
    void setFillConnectivity(int n);
    /// @brief Largest difference per colour channel (0 to 255) a filled voxel may have from
    /// the clicked one (0 at first: the same colour); -1 fills whatever the colour.
    int fillTolerance() const { return m_tolerance; }
    void setFillTolerance(int t);
    /// @brief In a slice view, whether the fill stays in the slice.
    bool fillInPlane() const { return m_inPlane; }
    void setFillInPlane(bool on);

    /// @brief What a click of the Select tool does: inspect a voxel (and move the slices
    /// there), or select a box, the connected voxels of a colour (Magic Wand), or every voxel
    /// of a colour. Shift adds to the selection, Ctrl takes from it.
    enum class SelectMode { Pick, Box, Wand, Colour, Brush };
    Q_ENUM(SelectMode)
    SelectMode selectMode() const { return m_selectMode; }
    void setSelectMode(SelectMode m);
    /// @brief The Magic Wand's neighbours (6 or 26) and, for the Wand and by colour, the
    /// largest difference per channel from the clicked colour (-1: any colour).
    int selectConnectivity() const { return m_selectConnectivity; }
    void setSelectConnectivity(int n);
    int selectTolerance() const { return m_selectTolerance; }
    void setSelectTolerance(int t);

    /// @brief What the Shape tool draws between its two corners, and whether a sphere or
    /// cylinder is a shell one voxel thick.
    enum class ShapeKind { Line, Ellipsoid, Cylinder };
    Q_ENUM(ShapeKind)
    ShapeKind shapeKind() const { return m_shapeKind; }
    void setShapeKind(ShapeKind k);
    bool shapeHollow() const { return m_shapeHollow; }
    void setShapeHollow(bool on);

Q_SIGNALS:
    void changed();

private:
    QString m_tool = QStringLiteral("select");
    int m_brushSize = 1;
    Shape m_shape = Shape::Cube;
    int m_mirror = 0;
    Rgba8 m_colour{230, 80, 60, 255};
    QList<Rgba8> m_recent;
    Mode m_boxMode = Mode::Add;
    int m_boxDepth = 1;
    Mode m_fillMode = Mode::Paint;
    int m_connectivity = 6;
    int m_tolerance = 0; // the same colour: "any colour" recoloured a whole model at one click
    SelectMode m_selectMode = SelectMode::Pick;
    int m_selectConnectivity = 6;
    int m_selectTolerance = 0;
    ShapeKind m_shapeKind = ShapeKind::Line;
    bool m_shapeHollow = false;
    bool m_inPlane = false;
};

} // namespace voxsmith
