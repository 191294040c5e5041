// The 3D view: voxels as lit cubes, the mesh overlay, the grid box, the slice plane, picking.
#pragma once

#include "document/document.h"
#include "tools/edittool.h"
#include "views/cellgrid.h"
#include "views/facebuffer.h"

#include <QElapsedTimer>
#include <QTimer>
#include <QOpenGLBuffer>
#include <QOpenGLExtraFunctions>
#include <QOpenGLShaderProgram>
#include <QOpenGLVertexArrayObject>
#include <QOpenGLWindow>
#include <QWidget>

#include <glm/mat4x4.hpp>

#include <array>
#include <optional>
#include <unordered_map>
#include <memory>
#include <thread>
#include <unordered_set>

namespace voxsmith {

/// @brief Orbit/pan/zoom view of the grid. Draws the exposed voxel faces (from a FaceBuffer,
/// which edits update block by block) that can face the camera, shaded with per-corner
/// ambient occlusion and edge lines, with coarser levels of detail
/// while the camera moves on big grids. Picks voxels by walking the grid along the mouse ray.
/// The tools work here too: the left button applies the current tool (orbiting with Select),
/// the right button orbits and the middle button pans.
///
/// The widget draws into a native OpenGL window of its own (QOpenGLWindow in a window
/// container) that lets input through to the widget: a frame then shows only the view's pixels,
/// where a QOpenGLWidget would have the whole main window composed again for each frame (on a
/// software rasterizer that took longer than drawing the voxels).
class VolumeView : public QWidget, protected QOpenGLExtraFunctions
{
    Q_OBJECT
public:
    VolumeView(Document *document, ToolBox *tools, QWidget *parent = nullptr);
    ~VolumeView() override;

    /// @brief Points the camera at the whole grid (or mesh).
    void frameAll();
    void setShowMesh(bool on);
    void setShowBounds(bool on);
    void setShowAxes(bool on);
    /// @brief Darker lines along the voxels' edges (faded out where voxels are a few pixels).
    void setShowEdges(bool on);
    bool showEdges() const { return m_showEdges; }
    /// @brief A grid on the ground the model stands on (the bottom of the grid box along the up axis).
    void setShowGround(bool on);
    bool showGround() const { return m_showGround; }
    /// @brief Draws the three slice planes through the document's cursor.
    void setShowSlicePlanes(bool on);
    bool showSlicePlanes() const { return m_showPlanes; }
    /// @brief Rotates the camera by the given angles (degrees), for keys and measurements.
    void orbit(float yawDegrees, float pitchDegrees);
    /// @brief The six views along the axes, named for a model standing on the up axis
    /// (front looks at its +Z face when Y is up, its -Y face when Z is up).
    enum class Preset { Front, Back, Right, Left, Top, Bottom };
    void setPreset(Preset preset);
    /// @brief The camera's turn around the up axis and its height, in degrees (kept in the settings).
    QPointF cameraAngles() const { return QPointF(m_yaw, m_pitch); }
    void setCameraAngles(const QPointF &yawPitch)
    {
        m_yaw = float(yawPitch.x());
        m_pitch = std::clamp(float(yawPitch.y()), -89.9f, 89.9f);
        update();
    }
    /// @brief Parallel projection (true) or perspective.
    void setOrthographic(bool on);
    bool isOrthographic() const { return m_ortho; }

    /// @brief Where a point in grid index space shows in the widget (y down).
    QPointF screenPosition(const glm::vec3 &indexPoint) const;

    /// @brief The voxel under widget position @p pos, if any.
    std::optional<glm::ivec3> pick(const QPoint &pos) const;
    using Hit = edit::FaceHit;
    /// @brief The ray under widget position @p pos, in grid index space.
    std::optional<edit::Ray> rayAt(const QPointF &pos) const;
    /// @brief The voxel under @p pos and the face the ray enters it by; voxels in @p skip
    /// (edit::key) count as empty.
    std::optional<Hit> pickFace(const QPoint &pos, const std::unordered_set<std::uint64_t> *skip = nullptr) const;
    /// @brief The face geometry shown at full detail.
    const FaceBuffer &faceBuffer() const { return m_faces; }
    /// @brief Widget position of the centre of voxel @p v (for tests and tools).
    QPointF project(const glm::ivec3 &v) const;
    QString renderer() const { return m_renderer; }
    std::size_t instanceCount() const;
    /// @brief Brings the view's data up to date now, as painting does (edits: only what they
    /// touched), and sends it to the GPU; for measurements.
    void syncGeometry();
    /// @brief Builds the view's data from scratch and sends it to the GPU, as a new grid does.
    void rebuildGeometry();
    /// @brief Faces drawn at full detail.
    std::size_t faceCount() const { return instanceCount(); }
    /// @brief Faces drawn by the last frame: fewer than faceCount() while moving on a
    /// software rasterizer (a coarser level of detail).
    std::size_t drawnFaceCount() const { return m_drawnFaces; }
    /// @brief Of those, the faces the last frame sent to the GPU: at full detail, only the
    /// sides that can face the camera.
    std::size_t sentFaceCount() const { return m_sentFaces; }
    /// @brief Forces the moving level of detail on or off (measurements).
    void setInteracting(bool on);
    /// @brief The GPU's own time for each frame's passes, measured with GL timer queries
    /// while timeGpu(true) is on (measurements: each frame then waits for its result).
    struct GpuTimes
    {
        std::vector<double> voxels, compose, lines; // ms per frame
        bool available = false;                     // the driver has timer queries
    };
    void timeGpu(bool on);
    const GpuTimes &gpuTimes() const { return m_gpuTimes; }
    /// @brief What the last frame drew of the voxels: all of them, only the screen region of
    /// what changed since the frame before (an edit), or none (the frame before's voxels with
    /// new lines over them: the hover, the slice planes, the selection's box).
    enum class VoxelPass { Full, Region, None };
    VoxelPass lastVoxelPass() const { return m_lastPass; }

    /// @brief Draws a frame now and shows it (measurements), as a scheduled frame would.
    void renderNow();
    /// @brief Draws a frame now and returns it with its alpha channel, as the view shows it.
    QImage grabFramebuffer();
    /// @brief The OpenGL context exists (the view has been shown once).
    bool isValid() const;
    void makeCurrent();
    void doneCurrent();
    QOpenGLContext *context() const;

Q_SIGNALS:
    void voxelHovered(glm::ivec3 voxel, bool valid);
    void rendererChanged(const QString &renderer);
    /// @brief The display's OpenGL cannot draw the view (too old, or shaders fail).
    void glProblem(const QString &message);
    /// @brief A frame reached the screen.
    void frameSwapped();

protected:
    void initializeGL();
    void paintGL();
    void resizeEvent(QResizeEvent *e) override;
    QSize sizeHint() const override { return {400, 300}; } // a share of the splitter like a slice view's
    void mousePressEvent(QMouseEvent *e) override;
    void mouseMoveEvent(QMouseEvent *e) override;
    void mouseReleaseEvent(QMouseEvent *e) override;
    void wheelEvent(QWheelEvent *e) override;
    void keyPressEvent(QKeyEvent *e) override;
    void enterEvent(QEnterEvent *) override { takeFocusOnHoverHere(); }
    void takeFocusOnHoverHere();
    // No focus frame is drawn: QWidget's handlers would repaint the whole view on focus changes.
    void focusInEvent(QFocusEvent *) override {}
    void focusOutEvent(QFocusEvent *) override {}

public:
    /// @brief One face of a coarse level's cell, drawn as an instance.
    struct Instance
    {
        float x, y, z, size;
        std::uint32_t rgba; ///< sRGB colour in the low 24 bits, the side in the high 8
    };
    struct Level
    {
        int scale = 1;
        std::vector<Instance> instances;
    };
    /// @brief What the view draws of one grid, built without the widget.
    struct Prepared
    {
        FaceBuffer faces;          // full detail, or a big grid's cells of scale voxels
        std::vector<Level> levels; // coarse levels for a moving camera
        int scale = 1;             // voxels a cell of faces is wide
        std::unique_ptr<CellGrid> cells; // a big grid's cells, which edits update
        bool facesPending = false; // a big grid's faces are left to the view to build (it shows the coarse levels meanwhile)
        bool big() const { return scale > 1; } // shown as cells only
        std::uint64_t voxels = 0;  // the grid it was made for (count and blocks)
        std::size_t blocks = 0;
    };
    /// @brief Builds the view data of @p grid on any thread: the background task that makes
    /// a grid builds it too, so the window does not stall when a big grid arrives.
    /// Grids with more than @p restBudget voxels that can show a face are shown as cells of
    /// 2^k voxels, as few as bring them within it. Reports to @p interrupter, and stops early
    /// when it says so (then the result is not to be used).
    /// With @p deferFaces, a big grid's faces are not built: the view shows its coarse levels
    /// (made from the cells) at once and builds the faces on a thread of its own.
    static std::shared_ptr<Prepared> prepare(const VoxelGrid &grid, std::size_t movingBudget, std::uint64_t restBudget = RestBudget,
                                             Interrupter *interrupter = nullptr, bool deferFaces = false);
    static constexpr std::uint64_t RestBudget = 8'000'000;
    /// @brief Faces drawn while the camera moves on this view's renderer.
    std::size_t movingBudget() const { return m_movingBudget; }
    /// @brief The next new grid (Change::Grid) uses @p data, if it was made for it.
    void adopt(std::shared_ptr<Prepared> data) { m_adopted = std::move(data); }

private:
    class Surface;
    friend class Surface;
    Surface *m_surface = nullptr;
    QWidget *m_container = nullptr; // holds m_surface
    /// Schedules a frame (the GL window's update(); QWidget::update() paints no GL).
    void requestFrame();
    void documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi);
    /// Records that the faces of voxels in [@p lo, @p hi] and around them may have changed on screen.
    void addDamage(const glm::ivec3 &lo, const glm::ivec3 &hi);
    void rebuildLevels();
    void rebuildCoarseLevels();
    /// Stops early (fewer levels) when @p interrupter says so.
    static std::vector<Level> coarseLevels(const FaceBuffer &faces, std::size_t movingBudget, int baseScale = 1, Interrupter *interrupter = nullptr);
    /// The same from a big grid's cells (the cells that show a face), before any faces exist.
    static std::vector<Level> coarseLevels(const VoxelGrid &cells, std::size_t movingBudget, int baseScale, Interrupter *interrupter);
    /// Builds the faces of m_cells on a thread (Prepared::facesPending); edits meanwhile wait
    /// in m_pendingEdits. finishFaces() waits for it and takes the faces in.
    void startFaces();
    void finishFaces();
    std::shared_ptr<Prepared> m_adopted;
    void setupInstanceVao(QOpenGLVertexArrayObject &vao, QOpenGLBuffer &buffer);
    void uploadFaces();
    /// @brief The mouse at @p pos (the last event's at @p last) as the tools take it.
    ToolEvent toolEvent(const QPoint &pos, const QPoint &last, QMouseEvent *e) const;
    void rebuildMeshLines();
    void cleanupGL();
    glm::mat4 viewProjection() const;
    /// @brief The unit vector from the camera's target to the eye.
    glm::vec3 towardsEye() const;
    /// @brief Makes a frame now, reads it into @p readBack when given, and shows it.
    void drawAndSwap(QImage *readBack);
    /// @brief The sides of voxel faces (FaceBuffer's order) that can face the camera.
    std::array<bool, FaceBuffer::Sides> visibleSides() const;
    /// @brief The two horizontal axes and the up axis the camera orbits with.
    struct CameraAxes { glm::vec3 a, b, up; };
    CameraAxes cameraAxes() const;
    glm::dvec3 gridExtent() const;
    void uploadLevel(int level);
    /// @brief A frame's stages (paintGL()): which level of detail to draw (-1: every face,
    /// else a coarse level while the camera moves), the voxels, then the lines.
    struct Lines;
    int drawnLevel();
    /// Draws the voxels; with @p region (framebuffer pixels) only the blocks that can show
    /// there (the caller scissors to it).
    void drawVoxels(const glm::mat4 &vp, int level, const QRect *region = nullptr);
    /// The entries of one side's faces to draw for @p region: the slots of the blocks whose box
    /// can show in it, merged into ranges.
    /// @p faces counts the voxel faces in them.
    std::vector<std::pair<std::size_t, std::size_t>> rangesIn(int side, const glm::mat4 &vp, const QRect &region, QSize frame, std::size_t &faces) const;
    /// Makes sure the voxel layer's framebuffer is @p size; false where it cannot be made.
    bool prepareLayer(QSize size);
    /// Draws the voxels into the layer: all of them, the changed region only, or nothing.
    void drawVoxelLayer(const glm::mat4 &vp, int level, QSize size);
    /// The layer to the window's framebuffer @p target (shading faces smaller than a pixel
    /// from the depth buffer's surface), through a frame of its own kept for the next.
    void composeLayer(const glm::mat4 &vp, QSize size, GLuint target);
    void shadeLayer(const glm::mat4 &vp, QSize size);
    struct Lights { glm::vec3 light, fill, up; };
    Lights lights() const;
    /// The framebuffer rectangle the boxes changed since the last layer can show in; nothing
    /// when that cannot be told (a box behind the eye) or is most of the view.
    std::optional<QRect> damageRect(const glm::mat4 &vp, QSize size) const;
    /// @brief The grid box, the ground, the axes and the slice planes' outlines.
    void addGuideLines(Lines &lines) const;
    /// @brief The inspected voxel, the selection's box, the hovered voxel and the tool's corner.
    void addMarkLines(Lines &lines);
    /// @brief The lines, then the slice planes themselves, translucent.
    void drawLines(const glm::mat4 &vp, const Lines &lines, GLuint depthTexture);

    Document *m_document;
    ToolBox *m_tools;
    FaceBuffer m_faces;          // full detail, or a big grid's cells
    std::vector<Level> m_levels; // coarse levels for a moving camera
    int m_faceScale = 1;         // voxels a cell of m_faces is wide (more than one: the grid is shown as cells only)
    std::unique_ptr<CellGrid> m_cells; // those cells
    std::thread m_facesThread;         // building m_cells' faces (startFaces())
    std::unique_ptr<FaceBuffer> m_builtFaces;
    std::unique_ptr<FlagInterrupter> m_facesCancel;
    std::vector<std::pair<glm::ivec3, glm::ivec3>> m_pendingEdits; // voxel boxes changed while the faces were built
    int m_uploadedLevel = -1;
    bool m_levelsDirty = true;
    bool m_coarseStale = false;
    QTimer m_coarseTimer;
    std::size_t m_glFaceCapacity[FaceBuffer::Sides] = {};
    bool m_tooling = false;      // the left button is applying a tool
    bool m_showPlanes = true;
    std::optional<glm::ivec3> m_shownCorner; // the tool's 3D corner the last requested frame shows
    bool m_settingHover = false, m_hoverIsMine = false, m_hoverDrawn = false;
    bool m_paintAfterStroke = false; // a slow full-detail paint waits for another view's stroke to end
    /// The voxels' last frame (colour, and depth that the lines are tested against), so that a
    /// frame draws again only the screen region of what changed since, or no voxels at all.
    struct Layer
    {
        GLuint fbo = 0, colour = 0, albedo = 0, depth = 0; // textures: the faces shaded, plain (see voxelFs), depth
        GLuint composedFbo = 0, composed = 0; // the frame's voxels as shown (composeFs): made again only where the layer changed
        std::optional<QRect> region;          // where the last pass drew (none: everywhere)
        bool composedValid = false;           // m_layer.composed shows the layer
        QSize size;
        bool tried = false, ok = false; // the framebuffer works on this driver (else voxels draw every frame)
        bool valid = false;             // holds the frame of the state below
        glm::mat4 vp{0.0f};
        int level = -2, up = -1, scale = 1;
        bool edges = false;
    };
    Layer m_layer;
    struct GpuTimer;
    std::unique_ptr<GpuTimer> m_gpuTimer; // while timeGpu() is on
    GpuTimes m_gpuTimes;
    std::vector<std::pair<glm::vec3, glm::vec3>> m_damage; // index-space boxes changed since the layer was drawn
    VoxelPass m_lastPass = VoxelPass::Full;
    mutable std::optional<std::pair<glm::ivec3, glm::ivec3>> m_blockBounds; // the grid's blocks' box, for visibleSides()
    /// Whether frames are cheap when only lines or a small region change (the layer works).
    bool redrawsRegions() const { return m_layer.ok || !m_layer.tried; }
    bool m_meshDirty = true;
    bool m_interacting = false;
    bool m_cameraMoved = false;
    QTimer m_restTimer;
    bool m_showMesh = false, m_showBounds = true, m_showAxes = true, m_showEdges = true, m_showGround = true;

    // Camera, in grid index space.
    glm::vec3 m_target{0.0f};
    float m_yaw = 35.0f, m_pitch = 25.0f, m_distance = 100.0f;
    bool m_ortho = false;
    QPoint m_lastPos, m_pressPos;
    Qt::MouseButton m_button = Qt::NoButton;

    bool m_glReady = false;
    QString m_renderer;
    std::size_t m_drawnFaces = 0, m_sentFaces = 0;
    std::size_t m_movingBudget = 60000; ///< faces while moving; set from the renderer in initializeGL()
    QOpenGLShaderProgram m_voxelProgram, m_coarseProgram, m_lineProgram, m_composeProgram;
    QOpenGLVertexArrayObject m_faceVao, m_coarseVao, m_lineVao; // m_faceVao has no attributes: faces come from textures
    QOpenGLBuffer m_instanceBuffer[FaceBuffer::Sides]; // one per side of the faces
    GLuint m_faceTextures[FaceBuffer::Sides] = {};      // buffer textures over m_instanceBuffer
    GLint m_maxTexels = 0;
    bool m_rgb32Faces = false; // the face textures' texels hold three words (else one)
    QOpenGLBuffer m_coarseBuffer{QOpenGLBuffer::VertexBuffer};
    QOpenGLBuffer m_lineBuffer{QOpenGLBuffer::VertexBuffer};
    std::vector<float> m_meshLines; // x y z r g b per vertex, in index space
};

} // namespace voxsmith
