// The 3D view: voxels as lit cubes, the mesh overlay, the grid box, the slice plane, picking.
#pragma once

#include "document.h"

#include <QElapsedTimer>
#include <QTimer>
#include <QOpenGLBuffer>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QOpenGLWidget>

#include <glm/mat4x4.hpp>

#include <optional>
#include <unordered_map>

namespace voxsmith {

/// @brief Orbit/pan/zoom view of the grid. Draws one instanced cube per voxel that has an
/// empty neighbour (the rest cannot be seen), with coarser levels of detail while the camera
/// moves on big grids. Picks voxels by walking the grid along the mouse ray.
class VolumeView : public QOpenGLWidget, protected QOpenGLExtraFunctions
{
    Q_OBJECT
public:
    explicit VolumeView(Document *document, QWidget *parent = nullptr);
    ~VolumeView() override;

    /// @brief Points the camera at the whole grid (or mesh).
    void frameAll();
    void setShowMesh(bool on);
    void setShowBounds(bool on);
    void setShowAxes(bool on);
    /// @brief Where the slice view is, drawn as a plane (axis -1 hides it).
    void setSlicePlane(int axis, int index);
    /// @brief Rotates the camera by the given angles (degrees), for keys and measurements.
    void orbit(float yawDegrees, float pitchDegrees);

    /// @brief The voxel under widget position @p pos, if any.
    std::optional<glm::ivec3> pick(const QPoint &pos) const;
    /// @brief Widget position of the centre of voxel @p v (for tests and tools).
    QPointF project(const glm::ivec3 &v) const;
    QString renderer() const { return m_renderer; }
    std::size_t instanceCount() const;
    /// @brief Faces drawn at full detail.
    std::size_t faceCount() const { return instanceCount(); }
    /// @brief Faces drawn by the last frame: fewer than faceCount() while moving on a
    /// software rasterizer (a coarser level of detail).
    std::size_t drawnFaceCount() const { return m_drawnFaces; }
    /// @brief Forces the moving level of detail on or off (measurements).
    void setInteracting(bool on);

Q_SIGNALS:
    void voxelHovered(glm::ivec3 voxel, bool valid);
    void voxelClicked(glm::ivec3 voxel, bool valid);
    void rendererChanged(const QString &renderer);
    /// @brief The display's OpenGL cannot draw the view (too old, or shaders fail).
    void glProblem(const QString &message);

protected:
    void initializeGL() override;
    void resizeGL(int w, int h) override;
    void paintGL() override;
    void mousePressEvent(QMouseEvent *e) override;
    void mouseMoveEvent(QMouseEvent *e) override;
    void mouseReleaseEvent(QMouseEvent *e) override;
    void wheelEvent(QWheelEvent *e) override;
    void keyPressEvent(QKeyEvent *e) override;

private:
    struct Instance
    {
        float x, y, z, size;
        std::uint32_t rgba;
    };
    struct Level
    {
        int scale = 1;
        std::vector<Instance> instances;
    };
    void documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi);
    void rebuildLevels();
    /// The exposed faces of a set of cells of @p scale voxels (key -> packed colour).
    static Level cellFaces(const std::unordered_map<std::uint64_t, std::uint32_t> &cells, int scale);
    void rebuildMeshLines();
    void cleanupGL();
    glm::mat4 viewProjection() const;
    glm::dvec3 gridExtent() const;
    void uploadLevel(int level);

    Document *m_document;
    std::vector<Level> m_levels;
    int m_uploadedLevel = -1;
    bool m_levelsDirty = true;
    bool m_meshDirty = true;
    bool m_interacting = false;
    bool m_cameraMoved = false;
    QTimer m_restTimer;
    bool m_showMesh = false, m_showBounds = true, m_showAxes = true;
    int m_sliceAxis = -1, m_sliceIndex = 0;

    // Camera, in grid index space.
    glm::vec3 m_target{0.0f};
    float m_yaw = 35.0f, m_pitch = 25.0f, m_distance = 100.0f;
    QPoint m_lastPos, m_pressPos;
    Qt::MouseButton m_button = Qt::NoButton;

    bool m_glReady = false;
    QString m_renderer;
    std::size_t m_drawnFaces = 0;
    std::size_t m_movingBudget = 60000; ///< faces while moving; set from the renderer in initializeGL()
    QOpenGLShaderProgram m_voxelProgram, m_lineProgram;
    QOpenGLVertexArrayObject m_voxelVao, m_lineVao;
    QOpenGLBuffer m_instanceBuffer{QOpenGLBuffer::VertexBuffer};
    QOpenGLBuffer m_lineBuffer{QOpenGLBuffer::VertexBuffer};
    std::vector<float> m_meshLines; // x y z r g b per vertex, in index space
};

} // namespace voxsmith
