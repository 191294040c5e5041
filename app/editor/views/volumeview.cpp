#include "views/volumeview.h"

#include <QVBoxLayout>

#include "document/editops.h"
#include "tools/edittool.h"
#include "views/viewfocus.h"
#include "voxelize/voxelizer.h"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QOpenGLTimerQuery>
#include <QSurfaceFormat>
#include <QWheelEvent>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <unordered_map>

namespace voxsmith {

namespace {

// Faces drawn while the camera (or the slice) moves. A software rasterizer (llvmpipe, 2 cores,
// 1280x720) orbits a 512^3 bunny at 20 fps with 60k faces against 14 fps with 150k and 2.8 fps
// at full detail (1.8M); a real GPU draws full detail at 60 fps, so it keeps it while moving.
constexpr std::size_t SoftwareMovingBudget = 60'000;
constexpr std::size_t HardwareMovingBudget = 8'000'000;

// The voxel faces' vertex shaders. Coarse levels draw one instance per cell face (a strip of
// four vertices), its side in the colour's alpha byte. Full detail draws one triangle per
// rectangle of faces (FaceBuffer::Face), side by side, three vertices that fetch their
// rectangle from a buffer texture: a right triangle with legs twice the rectangle's sides,
// whose half outside the rectangle the fragment shader discards. A software rasterizer's time
// goes to the vertices and triangles it is sent, not to pixels (at 512 a face is about a pixel),
// so one triangle a rectangle instead of two a face draws several times as fast; and it runs
// its pipeline once per instance, so a million instances would cost far more than one draw of
// three million vertices.
const char *voxelVsCommon = R"(#version 330 core
uniform mat4 uViewProjection;
// The rectangle's colour word (FaceBuffer::Face::rgba), occlusion and side, for the fragment
// shader: as few outputs as can be, since a software rasterizer sets up each one for every
// triangle.
flat out uvec4 vRect;
out vec2 vFace; // position on the rectangle, one unit a face (or cell)
// Each face's corners counter-clockwise seen from outside; the first is at (0, 0) on the face.
const ivec3 corners[24] = ivec3[24](
    ivec3(0, 0, 0), ivec3(0, 1, 0), ivec3(1, 1, 0), ivec3(1, 0, 0),
    ivec3(0, 0, 1), ivec3(1, 0, 1), ivec3(1, 1, 1), ivec3(0, 1, 1),
    ivec3(0, 0, 0), ivec3(1, 0, 0), ivec3(1, 0, 1), ivec3(0, 0, 1),
    ivec3(0, 1, 0), ivec3(0, 1, 1), ivec3(1, 1, 1), ivec3(1, 1, 0),
    ivec3(0, 0, 0), ivec3(0, 0, 1), ivec3(0, 1, 1), ivec3(0, 1, 0),
    ivec3(1, 0, 0), ivec3(1, 1, 0), ivec3(1, 1, 1), ivec3(1, 0, 1));
// Corner k (0-3) of a face, or with far = true the big triangle's corner beyond it: the first
// corner plus twice the way to corner k, stretched by the rectangle's size along u and v.
vec3 cornerOf(int side, int k, bool far, vec2 size)
{
    vec3 c = vec3(corners[side * 4 + k]);
    if (!far)
        return c;
    vec3 c0 = vec3(corners[side * 4]);
    int u = (3 - side / 2) % 3; // (axis + 1) % 3
    return c0 + 2.0 * (c - c0) * (c[u] != c0[u] ? size.x : size.y);
}
void emitCorner(vec4 posSize, int side, vec3 c, uvec3 rect)
{
    gl_Position = uViewProjection * vec4(posSize.xyz + c * posSize.w, 1.0);
    vRect = uvec4(rect, uint(side));
    int axis = 2 - side / 2;
    vFace = vec2(c[(axis + 1) % 3], c[(axis + 2) % 3]);
}
)";
const char *coarseVsMain = R"(
layout(location = 2) in vec4 iPosSize;
layout(location = 3) in vec4 iColour;
const int strip[4] = int[4](0, 1, 3, 2); // two triangles, counter-clockwise
void main()
{
    uvec4 c = uvec4(iColour * 255.0 + 0.5);
    emitCorner(iPosSize, int(c.a), cornerOf(int(c.a), strip[gl_VertexID], false, vec2(1.0)), uvec3(c.r | (c.g << 8) | (c.b << 16), 0u, 0u));
}
)";
const char *voxelVsMain = R"(
uniform usamplerBuffer uFaces; // six words a rectangle: x, y, z (floats), occlusion high, rgba, occlusion
uniform int uSide; // every rectangle of a draw is on one side
uniform float uScale; // voxels a face is wide: more than one for a big grid's cells
void main()
{
    int k = gl_VertexID % 3;
#ifdef RGB32_FACES // two texels of three words (OpenGL 4.0): a third of the fetches
    int base = (gl_VertexID / 3) * 2;
    uvec3 a = texelFetch(uFaces, base).rgb, b = texelFetch(uFaces, base + 1).rgb;
#else
    int base = (gl_VertexID / 3) * 6;
    uvec3 a = uvec3(texelFetch(uFaces, base).r, texelFetch(uFaces, base + 1).r, texelFetch(uFaces, base + 2).r);
    uvec3 b = uvec3(texelFetch(uFaces, base + 3).r, texelFetch(uFaces, base + 4).r, texelFetch(uFaces, base + 5).r);
#endif
    // The triangle's corners: the rectangle's first corner, then the far ones past its
    // second and fourth. A hole (both sizes 8) is degenerate: all three at its first corner.
    vec2 size = vec2(float((b.y >> 24) & 7u) + 1.0, float((b.y >> 27) & 7u) + 1.0);
    bool hole = (b.y & 0x3f000000u) == 0x3f000000u;
    int corner = hole || k == 0 ? 0 : (k == 1 ? 1 : 3);
    emitCorner(vec4(uintBitsToFloat(a) * uScale, uScale), uSide, cornerOf(uSide, corner, corner != 0, size), uvec3(b.y, b.z, b.x));
}
)";
// The rectangle's faces lie where vFace is in [0, width] x [0, height] (the rest of a
// full-detail triangle is discarded). The corners' occlusion (two bits each, corner (i, j) at
// number j (width + 1) + i, see FaceBuffer::Face) is blended bilinearly across each face. Voxel
// edges: a darker line of about a pixel along each face's border, faded out where faces get
// smaller than a few pixels. Faces smaller than a pixel cannot be shaded one by one without
// aliasing (a terrace of faces turned two ways makes rings and noise): the second output holds
// the plain colour and how far below a pixel the face is, and the compose pass shades such
// pixels from the surface the depth buffer shows instead (see composeFs).
const char *voxelFs = R"(#version 330 core
flat in uvec4 vRect; // rgba, occlusion, occlusion high, side
in vec2 vFace;
uniform vec3 uLight, uFill, uUp; // key light, fill light (camera side), the model's up
uniform bool uEdges;
layout(location = 0) out vec4 fragColour;
layout(location = 1) out vec4 fragAlbedo; // colour, and 0 (a face of pixels) to 1 (below a pixel)
const vec3 normals[6] = vec3[6](vec3(0, 0, -1), vec3(0, 0, 1), vec3(0, -1, 0), vec3(0, 1, 0), vec3(-1, 0, 0), vec3(1, 0, 0));
float cornerAt(int n)
{
    return float(((n < 16 ? vRect.y : vRect.z) >> uint(2 * (n & 15))) & 3u);
}
void main()
{
    vec2 size = vec2(float((vRect.x >> 24) & 7u) + 1.0, float((vRect.x >> 27) & 7u) + 1.0);
    if (vFace.x > size.x + 0.001 || vFace.y > size.y + 0.001)
        discard;
    vec2 uv = clamp(vFace, vec2(0.0), size);
    ivec2 cell = min(ivec2(uv), ivec2(size) - 1);
    vec2 t = uv - vec2(cell);
    int w = int(size.x) + 1, n = cell.y * w + cell.x;
    float occlusion = mix(mix(cornerAt(n), cornerAt(n + 1), t.x), mix(cornerAt(n + w), cornerAt(n + w + 1), t.x), t.y);
    // A light per face from a few directions, as voxel editors shade: the key light, a
    // dimmer fill from the other side, sky from above; then the corners' occlusion.
    vec3 normal = normals[vRect.w];
    float shade = 0.28 + 0.5 * max(dot(normal, uLight), 0.0) + 0.17 * max(dot(normal, uFill), 0.0) + 0.12 * (dot(normal, uUp) * 0.5 + 0.5);
    vec3 colour = vec3(float(vRect.x & 255u), float((vRect.x >> 8) & 255u), float((vRect.x >> 16) & 255u)) / 255.0;
    vec2 perPixel = max(fwidth(vFace), vec2(1e-6)); // faces per pixel
    float small = smoothstep(0.4, 1.2, max(perPixel.x, perPixel.y));
    vec3 c = colour * shade * (1.0 - 0.17 * occlusion * (1.0 - small));
    if (uEdges) {
        vec2 f = fract(vFace);
        vec2 pixels = min(f, 1.0 - f) / perPixel; // distance to the border, in pixels
        float line = 1.0 - smoothstep(0.4, 1.2, min(pixels.x, pixels.y));
        float fade = 1.0 - smoothstep(0.12, 0.25, max(perPixel.x, perPixel.y));
        c *= 1.0 - 0.3 * line * fade;
    }
    fragColour = vec4(c, 1.0);
    fragAlbedo = vec4(colour, small);
}
)";
// The voxel layer to the window: each pixel as its faces were shaded, or where they were
// smaller than a pixel, its plain colour lit by the normal of the surface the depth buffer
// shows, measured over a few pixels (a voxel's terrace is well under a pixel deep there, so
// the surface reads smooth), with the same lights as the faces.
const char *composeVs = R"(#version 330 core
void main()
{
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)); // a triangle over the screen
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";
const char *composeFs = R"(#version 330 core
uniform sampler2D uShaded, uAlbedo, uDepth;
uniform mat4 uInverse; // clip space to index space
uniform vec3 uLight, uFill, uUp, uTowardsEye;
uniform vec2 uSize;
out vec4 fragColour;
const int Reach = 3; // pixels (composeLayer() knows it)
vec3 pointAt(ivec2 p, float depth)
{
    vec4 w = uInverse * vec4((vec2(p) + 0.5) / uSize * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
    return w.xyz / w.w;
}
// The step from the centre towards the neighbour (on one axis) on the same surface: the side
// whose depth is nearer the centre's, none where both are background.
bool stepAlong(ivec2 p, ivec2 d, float depth, vec3 centre, out vec3 s)
{
    float a = texelFetch(uDepth, p + d, 0).r, b = texelFetch(uDepth, p - d, 0).r;
    bool useA = a < 1.0 && (b >= 1.0 || abs(a - depth) <= abs(b - depth));
    if (!useA && b >= 1.0)
        return false;
    s = useA ? pointAt(p + d, a) - centre : centre - pointAt(p - d, b);
    return true;
}
void main()
{
    ivec2 p = ivec2(gl_FragCoord.xy);
    fragColour = texelFetch(uShaded, p, 0);
    vec4 albedo = texelFetch(uAlbedo, p, 0);
    if (albedo.a <= 0.0) // a face of pixels, or the background
        return;
    float depth = texelFetch(uDepth, p, 0).r;
    ivec2 size = ivec2(uSize);
    if (p.x < Reach || p.y < Reach || p.x >= size.x - Reach || p.y >= size.y - Reach)
        return;
    vec3 centre = pointAt(p, depth), dx, dy;
    if (!stepAlong(p, ivec2(Reach, 0), depth, centre, dx) || !stepAlong(p, ivec2(0, Reach), depth, centre, dy))
        return;
    vec3 n = cross(dx, dy);
    if (dot(n, n) < 1e-12)
        return;
    n = normalize(n);
    if (dot(n, uTowardsEye) < 0.0)
        n = -n;
    float shade = 0.28 + 0.5 * max(dot(n, uLight), 0.0) + 0.17 * max(dot(n, uFill), 0.0) + 0.12 * (dot(n, uUp) * 0.5 + 0.5);
    fragColour = vec4(mix(fragColour.rgb, albedo.rgb * shade, albedo.a), 1.0);
}
)";
const char *lineVs = R"(#version 330 core
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec4 aColour;
uniform mat4 uViewProjection;
out vec4 vColour;
void main() { gl_Position = uViewProjection * vec4(aPos, 1.0); vColour = aColour; }
)";
// Lines are drawn over the voxel layer's colour and tested against its depth (uLayerDepth).
const char *lineFs = R"(#version 330 core
in vec4 vColour;
uniform sampler2D uDepth;
uniform bool uLayerDepth;
out vec4 fragColour;
void main()
{
    if (uLayerDepth && gl_FragCoord.z >= texelFetch(uDepth, ivec2(gl_FragCoord.xy), 0).r)
        discard;
    fragColour = vColour;
}
)";


// Cells of 2^k voxels that hold a voxel with a face, kept as 8^3 blocks of cells: a bit each
// and, in the order they came, each cell's colour (the first voxel's to reach it). Faces and
// cells come block by block, so the last block is remembered; no hash lookup per face.
class CellSet
{
public:
    struct Block
    {
        glm::ivec3 origin;
        std::array<std::uint64_t, 8> bits{}; // bit x + 8 y + 64 z
        std::vector<std::pair<std::uint16_t, std::uint32_t>> cells; // bit, packed colour
        bool has(int bit) const { return (bits[std::size_t(bit >> 6)] >> (bit & 63)) & 1u; }
    };
    static int bitOf(const glm::ivec3 &c) { return (c.x & 7) | ((c.y & 7) << 3) | ((c.z & 7) << 6); }
    static glm::ivec3 cellOf(const glm::ivec3 &origin, int bit) { return origin + glm::ivec3(bit & 7, (bit >> 3) & 7, bit >> 6); }

    void insert(const glm::ivec3 &c, std::uint32_t rgba)
    {
        const glm::ivec3 o = c & glm::ivec3(~7);
        if (!m_last || m_last->origin != o) {
            const auto [it, fresh] = m_index.try_emplace(key(o), std::uint32_t(m_blocks.size()));
            if (fresh)
                m_blocks.push_back(Block{o, {}, {}});
            m_last = &m_blocks[it->second];
        }
        const int bit = bitOf(c);
        std::uint64_t &w = m_last->bits[std::size_t(bit >> 6)];
        const std::uint64_t mask = std::uint64_t(1) << (bit & 63);
        if (w & mask)
            return;
        w |= mask;
        m_last->cells.emplace_back(std::uint16_t(bit), rgba);
        ++m_count;
    }
    const Block *find(const glm::ivec3 &origin) const
    {
        const auto it = m_index.find(key(origin));
        return it == m_index.end() ? nullptr : &m_blocks[it->second];
    }
    std::size_t size() const { return m_count; }
    const std::vector<Block> &blocks() const { return m_blocks; }
    void reserve(std::size_t blocks)
    {
        m_blocks.reserve(blocks);
        m_index.reserve(blocks);
    }

private:
    // Block coordinates biased by one, so that the blocks beside block 0 have keys too.
    static std::uint64_t key(const glm::ivec3 &o)
    {
        return std::uint64_t((o.x >> 3) + 1) | (std::uint64_t((o.y >> 3) + 1) << 21) | (std::uint64_t((o.z >> 3) + 1) << 42);
    }
    std::unordered_map<std::uint64_t, std::uint32_t> m_index;
    std::vector<Block> m_blocks;
    Block *m_last = nullptr; // the block of the last insert(), found again after a block is added
    std::size_t m_count = 0;
};

/// The exposed faces of a set of cells of @p scale voxels: one per cell side whose
/// neighbouring cell is empty.
VolumeView::Level cellFaces(const CellSet &cells, int scale)
{
    VolumeView::Level level;
    level.scale = scale;
    for (const CellSet::Block &b : cells.blocks()) {
        const CellSet::Block *beside[6];
        for (int f = 0; f < 6; ++f)
            beside[f] = cells.find(b.origin + FaceBuffer::FaceSteps[f] * 8);
        for (const auto &[bit, rgba] : b.cells) {
            const glm::ivec3 c = CellSet::cellOf(b.origin, bit);
            for (std::uint32_t f = 0; f < 6; ++f) {
                const glm::ivec3 n = c + FaceBuffer::FaceSteps[f];
                const CellSet::Block *holder = (n & glm::ivec3(~7)) == b.origin ? &b : beside[f];
                if (!holder || !holder->has(CellSet::bitOf(n)))
                    level.instances.push_back({float(c.x * scale), float(c.y * scale), float(c.z * scale), float(scale), rgba | (f << 24)});
            }
        }
    }
    return level;
}

} // namespace

// The native window the view draws in. It takes no input and no focus: the pointer and the
// keys reach the VolumeView widget under it, as they would a QOpenGLWidget.
class VolumeView::Surface : public QOpenGLWindow
{
public:
    explicit Surface(VolumeView *view) : m_view(view)
    {
        setFlags(flags() | Qt::WindowTransparentForInput | Qt::WindowDoesNotAcceptFocus);
        connect(this, &QOpenGLWindow::frameSwapped, view, &VolumeView::frameSwapped);
    }
    void initializeGL() override { m_view->initializeGL(); }
    void paintGL() override { m_view->paintGL(); }

private:
    VolumeView *m_view;
};

VolumeView::VolumeView(Document *document, ToolBox *tools, QWidget *parent)
    : QWidget(parent), m_document(document), m_tools(tools)
{
    m_surface = new Surface(this);
    m_container = QWidget::createWindowContainer(m_surface, this);
    m_container->setAttribute(Qt::WA_TransparentForMouseEvents);
    m_container->setFocusPolicy(Qt::NoFocus);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_container);
    setFocusPolicy(Qt::StrongFocus);
    setMouseTracking(true);
    setMinimumSize(200, 200);
    connect(document, &Document::changed, this, &VolumeView::documentChanged);
    connect(document, &Document::upAxisChanged, this, [this] { requestFrame(); });
    m_restTimer.setSingleShot(true);
    m_restTimer.setInterval(300);
    connect(&m_restTimer, &QTimer::timeout, this, [this] {
        if (m_button == Qt::NoButton) {
            m_interacting = false;
            requestFrame();
        }
    });
    // Coarse levels follow edits once the user pauses, so that orbiting finds them ready.
    m_coarseTimer.setSingleShot(true);
    m_coarseTimer.setInterval(800);
    connect(&m_coarseTimer, &QTimer::timeout, this, [this] {
        if (m_document->inStroke())
            m_coarseTimer.start(); // not in the middle of a stroke
        else if (m_coarseStale && !m_levelsDirty)
            rebuildCoarseLevels();
    });
    connect(document, &Document::strokeChanged, this, [this](bool active) {
        if (!active && m_paintAfterStroke) {
            m_paintAfterStroke = false;
            requestFrame();
        }
    });
    // A new tool: the cursor shape, and no hover box of the old one. Other changes (colour,
    // brush) draw nothing here, so they cost no frame.
    connect(tools, &ToolBox::currentChanged, this, [this](EditTool *t) {
        setCursor(t->cursor());
        if (m_hoverDrawn)
            requestFrame();
    });
    setCursor(tools->current()->cursor());
    // Of a tool's preview this view draws the corner picked in 3D: a box dragged in a slice
    // costs it no frame (a frame can take long on a software renderer).
    connect(tools, &ToolBox::previewChanged, this, [this] {
        const std::optional<glm::ivec3> corner = m_tools->current()->preview().corner;
        if (corner != m_shownCorner) {
            m_shownCorner = corner;
            requestFrame();
        }
    });
}

VolumeView::~VolumeView()
{
    if (m_facesThread.joinable()) {
        m_facesCancel->cancel();
        m_facesThread.join();
    }
    if (isValid()) {
        makeCurrent();
        cleanupGL();
        doneCurrent();
        disconnect(context(), nullptr, this, nullptr);
    }
    delete m_container; // and the GL window with it, while this view is still whole
}

bool VolumeView::isValid() const { return m_surface->isValid(); }
void VolumeView::makeCurrent() { m_surface->makeCurrent(); }
void VolumeView::doneCurrent() { m_surface->doneCurrent(); }
QOpenGLContext *VolumeView::context() const { return m_surface->context(); }
void VolumeView::requestFrame() { m_surface->update(); }

void VolumeView::resizeEvent(QResizeEvent *e)
{
    QWidget::resizeEvent(e);
    if (!m_cameraMoved)
        frameAll(); // keep the whole grid in view until the user takes the camera
}

void VolumeView::renderNow()
{
    drawAndSwap(nullptr);
}

QImage VolumeView::grabFramebuffer()
{
    QImage img;
    drawAndSwap(&img);
    return img;
}

void VolumeView::drawAndSwap(QImage *readBack)
{
    if (!m_surface->isExposed() || !isValid())
        return;
    m_surface->makeCurrent();
    paintGL();
    if (readBack) {
        const qreal dpr = m_surface->devicePixelRatio();
        const int w = int(width() * dpr), h = int(height() * dpr);
        QImage img(w, h, QImage::Format_RGBA8888);
        glBindFramebuffer(GL_FRAMEBUFFER, m_surface->defaultFramebufferObject());
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, img.bits());
        img.mirror(false, true);
        img.setDevicePixelRatio(dpr);
        *readBack = std::move(img);
    }
    m_surface->context()->swapBuffers(m_surface);
    Q_EMIT frameSwapped();
}

void VolumeView::cleanupGL()
{
    if (!m_glReady)
        return;
    m_faceVao.destroy();
    glDeleteTextures(FaceBuffer::Sides, m_faceTextures);
    std::fill(std::begin(m_faceTextures), std::end(m_faceTextures), 0);
    m_coarseVao.destroy();
    m_lineVao.destroy();
    for (auto &buffer : m_instanceBuffer)
        buffer.destroy();
    m_coarseBuffer.destroy();
    m_lineBuffer.destroy();
    m_voxelProgram.removeAllShaders();
    m_coarseProgram.removeAllShaders();
    m_lineProgram.removeAllShaders();
    m_composeProgram.removeAllShaders();
    if (m_layer.fbo) {
        glDeleteFramebuffers(1, &m_layer.fbo);
        glDeleteFramebuffers(1, &m_layer.composedFbo);
        const GLuint textures[4] = {m_layer.colour, m_layer.albedo, m_layer.depth, m_layer.composed};
        glDeleteTextures(4, textures);
    }
    m_layer = Layer{};
    m_gpuTimer.reset(); // its queries belong to this context
    m_glReady = false;
    m_uploadedLevel = -1;
    std::fill(std::begin(m_glFaceCapacity), std::end(m_glFaceCapacity), 0);
}

void VolumeView::setupInstanceVao(QOpenGLVertexArrayObject &vao, QOpenGLBuffer &buffer)
{
    vao.create();
    vao.bind();
    buffer.create();
    buffer.setUsagePattern(QOpenGLBuffer::DynamicDraw);
    buffer.bind();
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), nullptr);
    glVertexAttribDivisor(2, 1);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Instance), reinterpret_cast<void *>(4 * sizeof(float)));
    glVertexAttribDivisor(3, 1);
    vao.release();
}

void VolumeView::initializeGL()
{
    initializeOpenGLFunctions();
    // The context is recreated when the widget is re-parented: free and rebuild with it.
    connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, [this] {
        makeCurrent();
        cleanupGL();
        doneCurrent();
    });
    m_renderer = QString::fromUtf8(reinterpret_cast<const char *>(glGetString(GL_RENDERER)));
    m_movingBudget = Voxelizer::isSoftwareRenderer(m_renderer) ? SoftwareMovingBudget : HardwareMovingBudget;
    m_levelsDirty = true;
    Q_EMIT rendererChanged(m_renderer);
    const QSurfaceFormat f = context()->format();
    if (f.version() < qMakePair(3, 3)) {
        Q_EMIT glProblem(tr("The 3D view needs OpenGL 3.3; %1 offers %2.%3. Slices, the inspector and export still work.")
                             .arg(m_renderer).arg(f.majorVersion()).arg(f.minorVersion()));
        return;
    }
    // Three-word texels in a buffer texture came with OpenGL 4.0.
    m_rgb32Faces = f.version() >= qMakePair(4, 0) || context()->hasExtension("GL_ARB_texture_buffer_object_rgb32");
    m_voxelProgram.addShaderFromSourceCode(QOpenGLShader::Vertex, QByteArray(voxelVsCommon) + (m_rgb32Faces ? "#define RGB32_FACES\n" : "") + voxelVsMain);
    m_voxelProgram.addShaderFromSourceCode(QOpenGLShader::Fragment, voxelFs);
    m_coarseProgram.addShaderFromSourceCode(QOpenGLShader::Vertex, QByteArray(voxelVsCommon) + coarseVsMain);
    m_coarseProgram.addShaderFromSourceCode(QOpenGLShader::Fragment, voxelFs);
    m_lineProgram.addShaderFromSourceCode(QOpenGLShader::Vertex, lineVs);
    m_lineProgram.addShaderFromSourceCode(QOpenGLShader::Fragment, lineFs);
    m_composeProgram.addShaderFromSourceCode(QOpenGLShader::Vertex, composeVs);
    m_composeProgram.addShaderFromSourceCode(QOpenGLShader::Fragment, composeFs);
    if (!m_voxelProgram.link() || !m_coarseProgram.link() || !m_lineProgram.link() || !m_composeProgram.link()) {
        Q_EMIT glProblem(tr("The 3D view's shaders do not work on %1: %2")
                             .arg(m_renderer, m_voxelProgram.log() + m_coarseProgram.log() + m_lineProgram.log() + m_composeProgram.log()));
        return;
    }

    m_faceVao.create();
    glGenTextures(FaceBuffer::Sides, m_faceTextures);
    for (int side = 0; side < FaceBuffer::Sides; ++side) {
        QOpenGLBuffer &b = m_instanceBuffer[side];
        b.create();
        b.setUsagePattern(QOpenGLBuffer::DynamicDraw);
        b.bind();
        b.allocate(int(sizeof(FaceBuffer::Face)));
        glBindTexture(GL_TEXTURE_BUFFER, m_faceTextures[side]);
        glTexBuffer(GL_TEXTURE_BUFFER, m_rgb32Faces ? GL_RGB32UI : GL_R32UI, b.bufferId());
    }
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &m_maxTexels);
    setupInstanceVao(m_coarseVao, m_coarseBuffer);

    m_lineVao.create();
    m_lineVao.bind();
    m_lineBuffer.create();
    m_lineBuffer.setUsagePattern(QOpenGLBuffer::DynamicDraw);
    m_lineBuffer.bind();
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void *>(3 * sizeof(float)));
    m_lineVao.release();
    m_glReady = true;
    m_uploadedLevel = -1;
    std::fill(std::begin(m_glFaceCapacity), std::end(m_glFaceCapacity), 0); // nothing is on this context yet: the next upload is whole
    m_levelsDirty = true;
}


void VolumeView::addDamage(const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    // The region of the screen to draw again: the voxels whose faces can change (a big grid's
    // whole cells), as boxes in index space.
    const int s = m_faceScale;
    auto down = [s](int v) { return float((v >= 0 ? v : v - s + 1) / s * s); };
    const glm::vec3 dlo(down(lo.x - 1), down(lo.y - 1), down(lo.z - 1));
    const glm::vec3 dhi(down(hi.x + 1) + float(s), down(hi.y + 1) + float(s), down(hi.z + 1) + float(s));
    if (m_damage.size() >= 64) {
        // A long stroke between two frames: one box around it all.
        for (std::size_t i = 1; i < m_damage.size(); ++i) {
            m_damage[0].first = glm::min(m_damage[0].first, m_damage[i].first);
            m_damage[0].second = glm::max(m_damage[0].second, m_damage[i].second);
        }
        m_damage.resize(1);
    }
    m_damage.emplace_back(dlo, dhi);
}

void VolumeView::documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi)
{
    switch (what) {
    case Document::Change::Selection:
        requestFrame();
        return;
    case Document::Change::Hover:
        if (!m_settingHover)
            m_hoverIsMine = false;
        // The hovered voxel is drawn here only when this view's mouse set it (a frame can be
        // slow), and taken away when another view's mouse moves on.
        if ((m_settingHover && m_tools->current()->editsVoxels()) || m_hoverDrawn)
            requestFrame();
        return;
    case Document::Change::Cursor:
        if (m_showPlanes) {
            // The planes are lines over the voxels' last frame. Where that cannot be kept,
            // the coarse level is drawn while the slices are scrubbed, full detail once they rest.
            if (!redrawsRegions()) {
                m_interacting = true;
                m_restTimer.start();
            }
            requestFrame();
        }
        return;
    case Document::Change::Voxels:
        if (m_facesThread.joinable()) {
            m_pendingEdits.emplace_back(lo, hi); // the faces are being built from the cells
            requestFrame();
            return;
        }
        if (!m_levelsDirty && (m_faceScale == 1 || m_cells)) {
            // A big grid's cells first, then the faces of the cells that changed.
            if (!m_cells)
                m_faces.update(m_document->viewGrid(), lo, hi);
            else if (const auto changed = m_cells->update(m_document->viewGrid(), lo, hi))
                m_faces.update(m_cells->cells(), changed->first, changed->second);
            addDamage(lo, hi);
            if (m_blockBounds) {
                m_blockBounds->first = glm::min(m_blockBounds->first, VoxelBlock::originOf(lo));
                m_blockBounds->second = glm::max(m_blockBounds->second, VoxelBlock::originOf(hi) + VoxelBlock::Dim);
            }
            if (m_levels.size() > 0 || m_faces.faceCount() > m_movingBudget) {
                m_coarseStale = true;
                m_coarseTimer.start();
            }
        } else {
            m_levelsDirty = true;
        }
        // On a software renderer a full-detail frame of a big grid takes longer than a mouse
        // event should: where the view cannot draw only what changed, a stroke in a slice
        // view shows here at its end only.
        if (!redrawsRegions() && m_document->inStroke() && !m_tooling && m_movingBudget == SoftwareMovingBudget &&
            instanceCount() > m_movingBudget) {
            m_paintAfterStroke = true;
            return;
        }
        requestFrame();
        return;
    case Document::Change::Mesh:
    case Document::Change::Grid:
        m_levelsDirty = m_meshDirty = true;
        m_tooling = false;
        frameAll();
        if (what == Document::Change::Grid && m_movingBudget == SoftwareMovingBudget) {
            // A software rasterizer shows a new grid at the moving level first (a picture at
            // once), then full detail once that frame is on screen (the rest timer).
            m_interacting = true;
            m_restTimer.start();
        }
        return;
    }
}

glm::dvec3 VolumeView::gridExtent() const
{
    if (m_document->hasGrid())
        return glm::dvec3(m_document->grid().spec().dims);
    return glm::dvec3(64.0);
}

void VolumeView::takeFocusOnHoverHere()
{
    takeFocusOnHover(this); // F, the arrows, + and - without a click first
}

void VolumeView::frameAll()
{
    m_cameraMoved = false;
    const glm::vec3 ext(gridExtent());
    m_target = ext * 0.5f;
    // Fit the bounding sphere into the narrower of the two fields of view (40 degrees high).
    const float aspect = float(std::max(1, width())) / float(std::max(1, height()));
    const float half = std::min(glm::radians(20.0f), std::atan(std::tan(glm::radians(20.0f)) * aspect));
    m_distance = 0.5f * glm::length(ext) / std::sin(half) * 1.05f + 1.0f;
    requestFrame();
}

void VolumeView::setShowMesh(bool on) { m_showMesh = on; requestFrame(); }
void VolumeView::setShowBounds(bool on) { m_showBounds = on; requestFrame(); }
void VolumeView::setShowAxes(bool on) { m_showAxes = on; requestFrame(); }
void VolumeView::setShowEdges(bool on) { m_showEdges = on; requestFrame(); }
void VolumeView::setShowGround(bool on) { m_showGround = on; requestFrame(); }

void VolumeView::setShowSlicePlanes(bool on)
{
    m_showPlanes = on;
    requestFrame();
}

void VolumeView::orbit(float yaw, float pitch)
{
    m_yaw += yaw;
    m_pitch = std::clamp(m_pitch + pitch, -89.0f, 89.0f);
    requestFrame();
}

void VolumeView::setPreset(Preset preset)
{
    // Yaw 0 looks from the first horizontal axis (Z when Y is up, X when Z is up), 90 from the second.
    const bool yUp = m_document->upAxis() == 1;
    switch (preset) {
    case Preset::Front: m_yaw = yUp ? 0.0f : -90.0f; m_pitch = 0.0f; break;
    case Preset::Back: m_yaw = yUp ? 180.0f : 90.0f; m_pitch = 0.0f; break;
    case Preset::Right: m_yaw = yUp ? 90.0f : 0.0f; m_pitch = 0.0f; break;
    case Preset::Left: m_yaw = yUp ? -90.0f : 180.0f; m_pitch = 0.0f; break;
    case Preset::Top: m_yaw = yUp ? 0.0f : -90.0f; m_pitch = 89.9f; break;
    case Preset::Bottom: m_yaw = yUp ? 0.0f : -90.0f; m_pitch = -89.9f; break;
    }
    m_cameraMoved = true;
    requestFrame();
}

void VolumeView::setOrthographic(bool on)
{
    m_ortho = on;
    requestFrame();
}

void VolumeView::setInteracting(bool on)
{
    m_interacting = on;
    requestFrame();
}

std::size_t VolumeView::instanceCount() const
{
    return m_faces.faceCount();
}

void VolumeView::rebuildGeometry()
{
    m_levelsDirty = true;
    syncGeometry();
}

void VolumeView::syncGeometry()
{
    if (m_levelsDirty)
        rebuildLevels();
    finishFaces();
    if (m_glReady && isValid()) {
        makeCurrent();
        uploadFaces();
        doneCurrent();
    }
}

QPointF VolumeView::screenPosition(const glm::vec3 &p) const
{
    const glm::vec4 clip = viewProjection() * glm::vec4(p, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return QPointF((ndc.x * 0.5 + 0.5) * width(), (0.5 - ndc.y * 0.5) * height());
}

VolumeView::CameraAxes VolumeView::cameraAxes() const
{
    // The orbit turns around the document's up axis; (a, b, up) is right-handed.
    if (m_document->upAxis() == 1)
        return {glm::vec3(0, 0, 1), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};
    return {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
}

glm::vec3 VolumeView::towardsEye() const
{
    const float yaw = glm::radians(m_yaw), pitch = glm::radians(m_pitch);
    const CameraAxes axes = cameraAxes();
    return std::cos(pitch) * (std::cos(yaw) * axes.a + std::sin(yaw) * axes.b) + std::sin(pitch) * axes.up;
}

glm::mat4 VolumeView::viewProjection() const
{
    const CameraAxes axes = cameraAxes();
    const glm::vec3 eye = m_target + towardsEye() * m_distance;
    const glm::mat4 view = glm::lookAt(eye, m_target, axes.up);
    const float aspect = float(std::max(1, width())) / float(std::max(1, height()));
    // Near and far planes around what can be drawn (the grid box, the ground's margin round
    // it, edits outside it), so that the depth buffer resolves the surface finely: the compose
    // pass reads the surface's slope from it.
    const glm::vec3 ext(gridExtent());
    const float pad = 0.35f * std::max({ext.x, ext.y, ext.z});
    const glm::vec3 lo(-pad), hi = ext + pad;
    const glm::vec3 nearest = glm::clamp(eye, lo, hi);
    const glm::vec3 farthest(eye.x < 0.5f * (lo.x + hi.x) ? hi.x : lo.x, eye.y < 0.5f * (lo.y + hi.y) ? hi.y : lo.y,
                             eye.z < 0.5f * (lo.z + hi.z) ? hi.z : lo.z);
    const float farPlane = glm::length(farthest - eye) * 1.05f + 1.0f;
    const float nearPlane = std::max({0.9f * glm::length(nearest - eye), farPlane * 1e-4f, 0.01f});
    // Orthographic: the same framing as the perspective view at the target's distance.
    const float h = m_distance * std::tan(glm::radians(20.0f));
    const glm::mat4 proj = m_ortho ? glm::ortho(-h * aspect, h * aspect, -h, h, nearPlane, farPlane)
                                   : glm::perspective(glm::radians(40.0f), aspect, nearPlane, farPlane);
    return proj * view;
}

std::shared_ptr<VolumeView::Prepared> VolumeView::prepare(const VoxelGrid &grid, std::size_t movingBudget, std::uint64_t restBudget,
                                                          Interrupter *interrupter, bool deferFaces)
{
    NullInterrupter none;
    Interrupter &whole = interrupter ? *interrupter : none;
    auto out = std::make_shared<Prepared>();
    out->voxels = grid.voxelCount();
    out->blocks = grid.blockCount();
    if (grid.isEmpty())
        return out;
    // Grids too big to show voxel by voxel (4096 scans run to 10^8 voxels) start at cells,
    // drawn as their faces scaled up, as full detail is.
    if (const int scale = CellGrid::scaleFor(grid, restBudget); scale > 1) {
        out->scale = scale;
        PhaseInterrupter cells(whole, 0, 40), faces(whole, 40, 90);
        out->cells = std::make_unique<CellGrid>(grid, scale, &cells);
        if (deferFaces) {
            // A picture at once from the coarse levels; the view builds the faces after.
            PhaseInterrupter levels(whole, 40, 100);
            if (!whole.wasInterrupted(40))
                out->levels = coarseLevels(out->cells->cells(), movingBudget, scale, &levels);
            out->facesPending = true;
            return out;
        }
        if (!whole.wasInterrupted(40))
            out->faces.rebuild(out->cells->cells(), &faces);
        PhaseInterrupter levels(whole, 90, 100);
        if (!whole.wasInterrupted(90))
            out->levels = coarseLevels(out->faces, movingBudget, scale, &levels);
        return out;
    }
    // Full detail: every voxel face whose neighbour is empty (the others cannot be seen).
    PhaseInterrupter faces(whole, 0, 85);
    out->faces.rebuild(grid, &faces);
    PhaseInterrupter levels(whole, 85, 100);
    if (!whole.wasInterrupted(85))
        out->levels = coarseLevels(out->faces, movingBudget, 1, &levels);
    return out;
}

void VolumeView::startFaces()
{
    // The cells stay as they are meanwhile: edits wait in m_pendingEdits (finishFaces()).
    m_facesCancel = std::make_unique<FlagInterrupter>();
    m_facesThread = std::thread([this, cells = m_cells.get(), cancel = m_facesCancel.get()] {
        auto faces = std::make_unique<FaceBuffer>();
        faces->rebuild(cells->cells(), cancel);
        m_builtFaces = std::move(faces);
        QMetaObject::invokeMethod(this, [this] { finishFaces(); }, Qt::QueuedConnection);
    });
}

void VolumeView::finishFaces()
{
    if (!m_facesThread.joinable())
        return;
    m_facesThread.join();
    const bool cancelled = m_facesCancel->wasInterrupted(-1);
    std::unique_ptr<FaceBuffer> built = std::move(m_builtFaces);
    if (cancelled || !built)
        return; // a new grid came (rebuildLevels())
    m_faces = std::move(*built);
    for (const auto &[lo, hi] : std::exchange(m_pendingEdits, {}))
        if (const auto changed = m_cells->update(m_document->viewGrid(), lo, hi))
            m_faces.update(m_cells->cells(), changed->first, changed->second);
    m_layer.valid = false;
    m_uploadedLevel = -1;
    requestFrame();
}

void VolumeView::rebuildLevels()
{
    if (m_facesThread.joinable()) {
        m_facesCancel->cancel();
        finishFaces();
    }
    m_pendingEdits.clear();
    m_levelsDirty = false;
    m_coarseStale = false;
    m_uploadedLevel = -1;
    const VoxelGrid &grid = m_document->viewGrid();
    std::shared_ptr<Prepared> data = std::move(m_adopted);
    if (!data || data->voxels != grid.voxelCount() || data->blocks != grid.blockCount())
        data = prepare(grid, m_movingBudget); // nobody built it in the background
    m_faces = std::move(data->faces);
    m_levels = std::move(data->levels);
    m_faceScale = data->scale;
    m_cells = std::move(data->cells);
    m_layer.valid = false;
    m_damage.clear();
    m_blockBounds.reset();
    if (data->facesPending && m_cells)
        startFaces();
}

void VolumeView::rebuildCoarseLevels()
{
    m_coarseStale = false;
    m_uploadedLevel = -1;
    m_levels = coarseLevels(m_faces, m_movingBudget, m_faceScale);
}

namespace {
/// Coarser levels for a moving camera from @p cells, the cells of 2 base cells that hold one
/// with a face: cells of 2^k voxels (baseScale voxels a base cell), coloured by a voxel with a
/// face. Each level's cells come from the level below (a cell holds what its eight children
/// held), and only levels that can fit the budget get faces: the finer ones are never drawn.
std::vector<VolumeView::Level> levelsFrom(CellSet &cells, std::size_t movingBudget, int baseScale, Interrupter *interrupter)
{
    std::vector<VolumeView::Level> levels;
    for (int scale = 2; scale <= 64; scale *= 2) {
        if (interrupter && interrupter->wasInterrupted(50 + scale / 2))
            break;
        if (scale > 2) {
            CellSet parents;
            parents.reserve(cells.blocks().size() / 4 + 16);
            for (const CellSet::Block &b : cells.blocks())
                for (const auto &[bit, rgba] : b.cells)
                    parents.insert(CellSet::cellOf(b.origin, bit) / 2, rgba);
            cells = std::move(parents);
        }
        // A surface shows about two faces a cell: far more cells than the budget cannot fit it.
        if (cells.size() > 2 * movingBudget && scale < 64)
            continue;
        levels.push_back(cellFaces(cells, scale * baseScale));
        if (levels.back().instances.size() <= movingBudget)
            break;
    }
    return levels;
}
} // namespace

std::vector<VolumeView::Level> VolumeView::coarseLevels(const FaceBuffer &faces, std::size_t movingBudget, int baseScale, Interrupter *interrupter)
{
    if (faces.faceCount() <= movingBudget)
        return {};
    CellSet cells;
    cells.reserve(faces.faceCount() / 64 + 16);
    std::size_t seen = 0;
    bool stop = false;
    faces.forEachFace([&](const FaceBuffer::VoxelFace &f) {
        if ((++seen & 0xffff) == 0 && interrupter)
            stop = stop || interrupter->wasInterrupted(int(50 * seen / std::max<std::size_t>(1, faces.faceCount())));
        if (!stop)
            cells.insert(f.voxel / 2, f.colour);
    });
    return stop ? std::vector<Level>{} : levelsFrom(cells, movingBudget, baseScale, interrupter);
}

std::vector<VolumeView::Level> VolumeView::coarseLevels(const VoxelGrid &grid, std::size_t movingBudget, int baseScale, Interrupter *interrupter)
{
    // The voxels (a big grid's cells) that show a face are those the faces would be of.
    CellSet cells;
    cells.reserve(grid.blockCount() * 2 + 16);
    std::size_t seen = 0;
    for (const auto &b : grid.blocks()) {
        if ((++seen & 0x3ff) == 0 && interrupter && interrupter->wasInterrupted(int(50 * seen / grid.blockCount())))
            return {};
        const VoxelBlock::Mask exposed = FaceBuffer::exposedVoxels(grid, *b);
        for (int w = 0; w < VoxelBlock::Size / 64; ++w)
            for (std::uint64_t bits = exposed[std::size_t(w)]; bits; bits &= bits - 1) {
                const int off = w * 64 + std::countr_zero(bits);
                cells.insert((b->origin() + VoxelBlock::localOf(off)) / 2, FaceBuffer::colourOf(grid, *b->find(off)));
            }
    }
    return levelsFrom(cells, movingBudget, baseScale, interrupter);
}

void VolumeView::rebuildMeshLines()
{
    m_meshDirty = false;
    m_meshLines.clear();
    const TriangleMesh *mesh = m_document->mesh();
    if (!mesh || !m_document->hasGrid())
        return;
    const GridSpec &spec = m_document->grid().spec();
    const std::size_t step = std::max<std::size_t>(1, mesh->triangleCount() / 200'000); // a readable overlay, bounded
    for (std::size_t t = 0; t < mesh->triangleCount(); t += step)
        for (int e = 0; e < 3; ++e)
            for (int k : {e, (e + 1) % 3}) {
                const glm::dvec3 p = spec.worldToIndex(glm::dvec3(mesh->positions()[mesh->indices()[3 * t + std::size_t(k)]]));
                m_meshLines.insert(m_meshLines.end(), {float(p.x), float(p.y), float(p.z), 0.1f, 0.1f, 0.1f, 0.6f});
            }
}

void VolumeView::uploadLevel(int level)
{
    if (level == m_uploadedLevel || level < 0 || level >= int(m_levels.size()))
        return;
    const auto &inst = m_levels[std::size_t(level)].instances;
    m_coarseBuffer.bind();
    m_coarseBuffer.allocate(inst.data(), int(inst.size() * sizeof(Instance)));
    m_uploadedLevel = level;
}

void VolumeView::uploadFaces()
{
    // Only what edits changed goes to the GPU again; the buffers keep room to grow.
    for (int side = 0; side < FaceBuffer::Sides; ++side) {
        const std::vector<FaceBuffer::Face> &faces = m_faces.faces(side);
        QOpenGLBuffer &buffer = m_instanceBuffer[side];
        std::size_t &capacity = m_glFaceCapacity[side];
        buffer.bind();
        if (m_faces.wholeChanged() || faces.size() > capacity) {
            capacity = faces.size() + faces.size() / 4 + 1024;
            buffer.allocate(int(capacity * sizeof(FaceBuffer::Face)));
            buffer.write(0, faces.data(), int(faces.size() * sizeof(FaceBuffer::Face)));
        } else {
            // Ranges close together go as one write (a big edit changes thousands of blocks,
            // and each write is a call into the driver): the entries between them are sent
            // again as they are.
            std::vector<std::pair<std::size_t, std::size_t>> ranges = m_faces.dirtyRanges(side);
            std::sort(ranges.begin(), ranges.end());
            constexpr std::size_t Gap = 2048; // entries (48 KiB)
            for (std::size_t i = 0; i < ranges.size();) {
                const std::size_t first = ranges[i].first;
                std::size_t last = ranges[i].second;
                for (++i; i < ranges.size() && ranges[i].first <= last + Gap; ++i)
                    last = std::max(last, ranges[i].second);
                buffer.write(int(first * sizeof(FaceBuffer::Face)), faces.data() + first, int((last - first) * sizeof(FaceBuffer::Face)));
            }
        }
    }
    m_faces.markUploaded();
}

std::array<bool, FaceBuffer::Sides> VolumeView::visibleSides() const
{
    // A face is seen from the side its normal points to. In parallel projection that is the
    // view direction's sign per axis; in perspective, where the eye is against the grid's box
    // (a side whose faces all lie behind the eye cannot show).
    const glm::vec3 dir = towardsEye();
    const glm::vec3 eye = m_target + dir * m_distance;
    // The box of the blocks (edits may reach outside the grid's dimensions): found once for a
    // grid, then grown with each edit (a box too big only shows a side more).
    if (!m_blockBounds) {
        glm::ivec3 blo(0x7fffffff), bhi(-0x7fffffff);
        if (m_document->hasGrid())
            for (const auto &b : m_document->grid().blocks()) {
                blo = glm::min(blo, b->origin());
                bhi = glm::max(bhi, b->origin() + VoxelBlock::Dim);
            }
        m_blockBounds = std::pair{blo, bhi};
    }
    const glm::vec3 lo(m_blockBounds->first), hi(m_blockBounds->second);
    std::array<bool, FaceBuffer::Sides> out{};
    for (int side = 0; side < FaceBuffer::Sides; ++side) {
        const glm::ivec3 n = FaceBuffer::FaceSteps[side];
        const int axis = n.x ? 0 : (n.y ? 1 : 2);
        if (m_ortho)
            out[std::size_t(side)] = float(n[axis]) * dir[axis] > -1e-4f;
        else
            out[std::size_t(side)] = n[axis] > 0 ? eye[axis] > lo[axis] : eye[axis] < hi[axis];
    }
    return out;
}

/// Coloured line segments (x y z r g b a per end) for the line program.
struct VolumeView::Lines
{
    std::vector<float> data;
    void line(glm::vec3 a, glm::vec3 b, glm::vec4 c)
    {
        data.insert(data.end(), {a.x, a.y, a.z, c.r, c.g, c.b, c.a, b.x, b.y, b.z, c.r, c.g, c.b, c.a});
    }
    /// The twelve edges of the box from @p lo to @p hi.
    void box(glm::vec3 lo, glm::vec3 hi, glm::vec4 c)
    {
        for (int i = 0; i < 12; ++i) {
            const int a = i / 4, j = i % 4;
            glm::vec3 p = lo, q = lo;
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            p[u] = q[u] = (j & 1) ? hi[u] : lo[u];
            p[v] = q[v] = (j & 2) ? hi[v] : lo[v];
            q[a] = hi[a];
            line(p, q, c);
        }
    }
};

namespace {

const glm::vec4 PlaneColours[3] = {{0.95f, 0.3f, 0.25f, 1.0f}, {0.35f, 0.9f, 0.35f, 1.0f}, {0.35f, 0.55f, 1.0f, 1.0f}};

} // namespace

/// Three timer queries, one per pass of a frame.
struct VolumeView::GpuTimer
{
    QOpenGLTimerQuery voxels, compose, lines;
    bool ok = false;
    GpuTimer() { ok = voxels.create() && compose.create() && lines.create(); }
};

void VolumeView::timeGpu(bool on)
{
    m_gpuTimes = GpuTimes{};
    if (!on) {
        if (m_gpuTimer && isValid()) {
            makeCurrent();
            m_gpuTimer.reset();
            doneCurrent();
        }
        m_gpuTimer.reset();
        return;
    }
    makeCurrent();
    m_gpuTimer = std::make_unique<GpuTimer>();
    m_gpuTimes.available = m_gpuTimer->ok;
    doneCurrent();
    if (!m_gpuTimes.available)
        m_gpuTimer.reset();
}

/// Runs @p pass, timed by @p query when it is given.
template<class F>
void timedPass(QOpenGLTimerQuery *query, F &&pass)
{
    if (query)
        query->begin();
    pass();
    if (query)
        query->end();
}

void VolumeView::paintGL()
{
    const qreal dpr = m_surface->devicePixelRatio();
    const QSize size(int(width() * dpr), int(height() * dpr));
    glViewport(0, 0, size.width(), size.height());
    glClearColor(0.18f, 0.19f, 0.22f, 1.0f);
    if (!m_glReady) {
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        return; // initializeGL reported why
    }
    if (m_levelsDirty)
        rebuildLevels();
    if (m_meshDirty)
        rebuildMeshLines();
    const glm::mat4 vp = viewProjection();
    const int level = drawnLevel();
    const GLuint target = m_surface->defaultFramebufferObject();
    const bool layered = prepareLayer(size);
    glEnable(GL_DEPTH_TEST);
    GpuTimer *timer = m_gpuTimer.get();
    timedPass(timer ? &timer->voxels : nullptr, [&] {
        if (layered) {
            // The voxels into their layer (what changed, if anything), copied to the window;
            // the lines over it.
            glBindFramebuffer(GL_FRAMEBUFFER, m_layer.fbo);
            drawVoxelLayer(vp, level, size);
        } else {
            glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
            drawVoxels(vp, level);
            m_lastPass = VoxelPass::Full;
        }
    });
    timedPass(timer ? &timer->compose : nullptr, [&] {
        if (layered) {
            composeLayer(vp, size, target);
            glEnable(GL_DEPTH_TEST);
            glClear(GL_DEPTH_BUFFER_BIT);
        }
    });
    timedPass(timer ? &timer->lines : nullptr, [&] {
        Lines lines;
        addGuideLines(lines);
        addMarkLines(lines);
        if (m_showMesh)
            lines.data.insert(lines.data.end(), m_meshLines.begin(), m_meshLines.end());
        drawLines(vp, lines, layered ? m_layer.depth : 0);
    });
    if (timer) {
        // Waits for the GPU (a measurement's frames may): nanoseconds to milliseconds.
        m_gpuTimes.voxels.push_back(double(timer->voxels.waitForResult()) * 1e-6);
        m_gpuTimes.compose.push_back(double(timer->compose.waitForResult()) * 1e-6);
        m_gpuTimes.lines.push_back(double(timer->lines.waitForResult()) * 1e-6);
    }
}

bool VolumeView::prepareLayer(QSize size)
{
    if (m_layer.tried && !m_layer.ok)
        return false;
    if (m_layer.ok && m_layer.size == size)
        return true;
    m_layer.tried = true;
    m_layer.valid = false;
    m_layer.composedValid = false;
    m_layer.size = size;
    if (!m_layer.fbo) {
        glGenFramebuffers(1, &m_layer.fbo);
        glGenTextures(1, &m_layer.colour);
        glGenTextures(1, &m_layer.albedo);
        glGenTextures(1, &m_layer.depth);
        glGenFramebuffers(1, &m_layer.composedFbo);
        glGenTextures(1, &m_layer.composed);
    }
    auto texture = [&](GLuint t, GLint format, GLenum layout, GLenum type) {
        glBindTexture(GL_TEXTURE_2D, t);
        glTexImage2D(GL_TEXTURE_2D, 0, format, size.width(), size.height(), 0, layout, type, nullptr);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    };
    texture(m_layer.colour, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
    texture(m_layer.albedo, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
    texture(m_layer.depth, GL_DEPTH_COMPONENT24, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_NONE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, m_layer.fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_layer.colour, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, m_layer.albedo, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, m_layer.depth, 0);
    const GLenum outputs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, outputs);
    m_layer.ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    texture(m_layer.composed, GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, m_layer.composedFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_layer.composed, 0);
    m_layer.ok = m_layer.ok && glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, m_surface->defaultFramebufferObject());
    return m_layer.ok;
}

void VolumeView::drawVoxelLayer(const glm::mat4 &vp, int level, QSize size)
{
    // The layer as it is serves when nothing it shows has changed but the voxels in m_damage:
    // then only their region of the screen is drawn again. A moving camera's coarse level is
    // drawn whole (the camera moved).
    const int up = m_document->upAxis();
    const bool same = m_layer.valid && level < 0 && m_layer.level == level && m_layer.vp == vp && m_layer.up == up &&
                      m_layer.edges == m_showEdges && m_layer.scale == m_faceScale && !m_faces.wholeChanged();
    std::optional<QRect> region;
    if (same) {
        region = damageRect(vp, size);
        if (region && region->isEmpty()) {
            m_damage.clear(); // nothing changed on screen
            m_lastPass = VoxelPass::None;
            return;
        }
    }
    if (region) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(region->x(), region->y(), region->width(), region->height());
    }
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    drawVoxels(vp, level, region ? &*region : nullptr);
    glDisable(GL_SCISSOR_TEST);
    m_damage.clear();
    m_layer.valid = true;
    m_layer.vp = vp;
    m_layer.level = level;
    m_layer.up = up;
    m_layer.edges = m_showEdges;
    m_layer.scale = m_faceScale;
    m_layer.region = region;
    m_lastPass = region ? VoxelPass::Region : VoxelPass::Full;
}

VolumeView::Lights VolumeView::lights() const
{
    // The lights turn with the model's up axis: the key light high on one side, the fill
    // lower on the other.
    const CameraAxes axes = cameraAxes();
    return {glm::normalize(0.4f * axes.a + 0.3f * axes.b + 0.85f * axes.up), glm::normalize(-0.6f * axes.a - 0.5f * axes.b + 0.3f * axes.up), axes.up};
}

void VolumeView::composeLayer(const glm::mat4 &vp, QSize size, GLuint target)
{
    // A frame of all new voxels (a moving camera's) is shaded straight to the window. Others
    // keep what they show in m_layer.composed, shade again there only where the voxel pass drew
    // (nowhere: the lines alone changed), and copy it to the window.
    glDisable(GL_DEPTH_TEST);
    if (m_lastPass == VoxelPass::Full) {
        m_layer.composedValid = false;
        glBindFramebuffer(GL_FRAMEBUFFER, target);
        shadeLayer(vp, size);
        return;
    }
    if (m_lastPass == VoxelPass::Region || !m_layer.composedValid) {
        glBindFramebuffer(GL_FRAMEBUFFER, m_layer.composedFbo);
        if (m_layer.region && m_layer.composedValid) {
            // Grown by the pixels composeFs looks across (Reach): those around the region see
            // into it.
            const QRect r = m_layer.region->adjusted(-3, -3, 3, 3) & QRect(QPoint(0, 0), size);
            glEnable(GL_SCISSOR_TEST);
            glScissor(r.x(), r.y(), r.width(), r.height());
        }
        shadeLayer(vp, size);
        glDisable(GL_SCISSOR_TEST);
        m_layer.composedValid = true;
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_layer.composedFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, target);
    glBlitFramebuffer(0, 0, size.width(), size.height(), 0, 0, size.width(), size.height(), GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, target);
}

/// composeFs over the whole framebuffer (or its scissor).
void VolumeView::shadeLayer(const glm::mat4 &vp, QSize size)
{
    m_composeProgram.bind();
    const Lights l = lights();
    const glm::mat4 inverse = glm::inverse(vp);
    const glm::vec3 towards = towardsEye();
    glUniformMatrix4fv(m_composeProgram.uniformLocation("uInverse"), 1, GL_FALSE, glm::value_ptr(inverse));
    glUniform3f(m_composeProgram.uniformLocation("uLight"), l.light.x, l.light.y, l.light.z);
    glUniform3f(m_composeProgram.uniformLocation("uFill"), l.fill.x, l.fill.y, l.fill.z);
    glUniform3f(m_composeProgram.uniformLocation("uUp"), l.up.x, l.up.y, l.up.z);
    glUniform3f(m_composeProgram.uniformLocation("uTowardsEye"), towards.x, towards.y, towards.z);
    glUniform2f(m_composeProgram.uniformLocation("uSize"), float(size.width()), float(size.height()));
    const GLuint textures[3] = {m_layer.colour, m_layer.albedo, m_layer.depth};
    const char *names[3] = {"uShaded", "uAlbedo", "uDepth"};
    for (int i = 0; i < 3; ++i) {
        glActiveTexture(GLenum(GL_TEXTURE0 + i));
        glBindTexture(GL_TEXTURE_2D, textures[i]);
        glUniform1i(m_composeProgram.uniformLocation(names[i]), i);
    }
    m_faceVao.bind(); // no attributes: the triangle comes from gl_VertexID
    glDrawArrays(GL_TRIANGLES, 0, 3);
    m_faceVao.release();
    for (int i = 2; i >= 0; --i) {
        glActiveTexture(GLenum(GL_TEXTURE0 + i));
        glBindTexture(GL_TEXTURE_2D, 0);
    }
    m_composeProgram.release();
}

std::optional<QRect> VolumeView::damageRect(const glm::mat4 &vp, QSize size) const
{
    if (m_damage.empty())
        return QRect();
    float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
    for (const auto &[lo, hi] : m_damage)
        for (int c = 0; c < 8; ++c) {
            const glm::vec4 p = vp * glm::vec4(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z, 1.0f);
            if (p.w < 1e-4f)
                return std::nullopt; // behind the eye: its projection cannot be told
            const float x = (p.x / p.w * 0.5f + 0.5f) * float(size.width()), y = (p.y / p.w * 0.5f + 0.5f) * float(size.height());
            x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
    // Two pixels more each way: the edge lines and the rasterizer's rounding.
    const QRect r = QRect(QPoint(int(std::floor(x0)) - 2, int(std::floor(y0)) - 2), QPoint(int(std::ceil(x1)) + 2, int(std::ceil(y1)) + 2))
                        .intersected(QRect(QPoint(0, 0), size));
    if (std::int64_t(r.width()) * r.height() * 2 > std::int64_t(size.width()) * size.height())
        return std::nullopt; // most of the view: as quick to draw it all
    return r;
}

std::vector<std::pair<std::size_t, std::size_t>> VolumeView::rangesIn(int side, const glm::mat4 &vp, const QRect &region, QSize frame,
                                                                      std::size_t &faces) const
{
    // The region's four sides as planes in index space: clip x >= xmin w and so on, from the
    // rows of the projection. A block is left out when its box lies wholly outside one.
    const glm::vec4 rx(vp[0][0], vp[1][0], vp[2][0], vp[3][0]), ry(vp[0][1], vp[1][1], vp[2][1], vp[3][1]);
    const glm::vec4 rw(vp[0][3], vp[1][3], vp[2][3], vp[3][3]);
    auto ndc = [](int px, int n) { return 2.0f * float(px) / float(std::max(1, n)) - 1.0f; };
    const float xmin = ndc(region.left(), frame.width()), xmax = ndc(region.right() + 1, frame.width());
    const float ymin = ndc(region.top(), frame.height()), ymax = ndc(region.bottom() + 1, frame.height());
    const glm::vec4 planes[4] = {rx - xmin * rw, xmax * rw - rx, ry - ymin * rw, ymax * rw - ry};
    const float span = float(VoxelBlock::Dim * m_faceScale);
    std::vector<std::pair<std::size_t, std::size_t>> ranges;
    m_faces.forEachSlot(side, [&](const glm::ivec3 &origin, std::size_t first, std::size_t count, std::size_t slotFaces) {
        const glm::vec3 lo = glm::vec3(origin) * float(m_faceScale);
        for (const glm::vec4 &p : planes) {
            // The box's corner farthest along the plane's normal.
            const glm::vec3 c(p.x > 0 ? lo.x + span : lo.x, p.y > 0 ? lo.y + span : lo.y, p.z > 0 ? lo.z + span : lo.z);
            if (p.x * c.x + p.y * c.y + p.z * c.z + p.w < 0.0f)
                return;
        }
        ranges.emplace_back(first, first + count);
        faces += slotFaces;
    });
    // Ranges a few entries apart go as one draw: what lies between is drawn too, harmlessly.
    std::sort(ranges.begin(), ranges.end());
    std::vector<std::pair<std::size_t, std::size_t>> merged;
    for (const auto &r : ranges) {
        if (!merged.empty() && r.first <= merged.back().second + 256)
            merged.back().second = std::max(merged.back().second, r.second);
        else
            merged.push_back(r);
    }
    return merged;
}

int VolumeView::drawnLevel()
{
    // Full detail (a big grid's cells), or a coarse level while moving and while the faces
    // are being built.
    const bool building = m_facesThread.joinable();
    if (!building && (!m_interacting || m_faces.faceCount() <= m_movingBudget))
        return -1;
    if (m_coarseStale)
        rebuildCoarseLevels();
    if (m_levels.empty())
        return -1;
    int level = 0;
    while (level + 1 < int(m_levels.size()) && m_levels[std::size_t(level)].instances.size() > m_movingBudget)
        ++level;
    return level;
}

void VolumeView::drawVoxels(const glm::mat4 &vp, int level, const QRect *region)
{
    m_drawnFaces = m_sentFaces = 0;
    if (level < 0 && m_faces.faceCount() == 0)
        return;
    const Lights l = lights();
    auto useProgram = [&](QOpenGLShaderProgram &p) {
        p.bind();
        glUniformMatrix4fv(p.uniformLocation("uViewProjection"), 1, GL_FALSE, glm::value_ptr(vp));
        glUniform3f(p.uniformLocation("uLight"), l.light.x, l.light.y, l.light.z);
        glUniform3f(p.uniformLocation("uFill"), l.fill.x, l.fill.y, l.fill.z);
        glUniform3f(p.uniformLocation("uUp"), l.up.x, l.up.y, l.up.z);
        glUniform1i(p.uniformLocation("uEdges"), m_showEdges ? 1 : 0);
    };
    glEnable(GL_CULL_FACE); // faces wind counter-clockwise seen from outside
    if (level >= 0) {
        useProgram(m_coarseProgram);
        uploadLevel(level);
        m_coarseVao.bind();
        m_drawnFaces = m_sentFaces = m_levels[std::size_t(level)].instances.size();
        glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(m_drawnFaces));
        m_coarseVao.release();
    } else {
        useProgram(m_voxelProgram);
        glUniform1i(m_voxelProgram.uniformLocation("uFaces"), 0);
        glUniform1f(m_voxelProgram.uniformLocation("uScale"), float(m_faceScale));
        uploadFaces();
        // Only the sides that can face the camera: about half the faces from outside.
        const auto visible = visibleSides();
        m_drawnFaces = m_faces.faceCount();
        m_faceVao.bind();
        glActiveTexture(GL_TEXTURE0);
        for (int side = 0; side < FaceBuffer::Sides; ++side) {
            if (!visible[std::size_t(side)])
                continue;
            // A buffer texture holds at least 64k texels (OpenGL 3.3), 128M on llvmpipe and
            // current GPUs: far more than the faces of the grids shown voxel by voxel.
            const std::size_t n = std::min(m_faces.faces(side).size(), std::size_t(m_maxTexels) / (m_rgb32Faces ? 2 : 6));
            glBindTexture(GL_TEXTURE_BUFFER, m_faceTextures[side]);
            glUniform1i(m_voxelProgram.uniformLocation("uSide"), side);
            if (region) {
                const QSize frame(int(width() * m_surface->devicePixelRatio()), int(height() * m_surface->devicePixelRatio()));
                for (const auto &[first, last] : rangesIn(side, vp, *region, frame, m_sentFaces)) {
                    const std::size_t end = std::min(last, n);
                    if (first < end)
                        glDrawArrays(GL_TRIANGLES, GLint(3 * first), GLsizei(3 * (end - first)));
                }
                continue;
            }
            m_sentFaces += m_faces.faceCount(side);
            glDrawArrays(GL_TRIANGLES, 0, GLsizei(3 * n)); // holes are degenerate
        }
        glBindTexture(GL_TEXTURE_BUFFER, 0);
        m_faceVao.release();
    }
    glDisable(GL_CULL_FACE);
}

void VolumeView::addGuideLines(Lines &lines) const
{
    const glm::vec3 ext(gridExtent());
    if (m_showBounds && m_document->hasGrid())
        lines.box(glm::vec3(0.0f), ext, glm::vec4(0.7f, 0.7f, 0.75f, 1.0f));
    if (m_showGround && m_document->hasGrid()) {
        // The ground under the model: the grid box's floor along the up axis and a margin
        // around it, in squares of a power of two voxels, about sixteen across the model.
        const int up = m_document->upAxis() == 1 ? 1 : 2;
        const int u = 0, v = up == 1 ? 2 : 1; // the two axes across the ground
        const float longest = std::max(ext[u], ext[v]);
        float step = 1.0f;
        while (longest / step > 16.0f)
            step *= 2.0f;
        const float margin = std::ceil(longest * 0.25f / step) * step;
        const float u0 = -margin, u1 = std::ceil((ext[u] + margin) / step) * step;
        const float v0 = -margin, v1 = std::ceil((ext[v] + margin) / step) * step;
        const glm::vec4 colour(0.55f, 0.57f, 0.62f, 0.35f);
        // Lines across axis @p a at every step from a0 to a1, running along axis b from b0 to b1.
        auto rule = [&](int a, float a0, float a1, int b, float b0, float b1) {
            for (float t = a0; t <= a1 + 0.5f * step; t += step) {
                glm::vec3 p(0.0f), q(0.0f);
                p[a] = q[a] = t;
                p[b] = b0;
                q[b] = b1;
                lines.line(p, q, colour);
            }
        };
        rule(u, u0, u1, v, v0, v1);
        rule(v, v0, v1, u, u0, u1);
    }
    if (m_showAxes) {
        const float len = std::max({ext.x, ext.y, ext.z}) * 0.15f;
        lines.line(glm::vec3(0.0f), glm::vec3(len, 0, 0), glm::vec4(0.95f, 0.25f, 0.2f, 1));
        lines.line(glm::vec3(0.0f), glm::vec3(0, len, 0), glm::vec4(0.3f, 0.85f, 0.3f, 1));
        lines.line(glm::vec3(0.0f), glm::vec3(0, 0, len), glm::vec4(0.3f, 0.5f, 1.0f, 1));
    }
    if (m_showPlanes && m_document->hasGrid())
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 lo(0.0f), hi = ext;
            lo[axis] = float(m_document->cursor()[axis]);
            hi[axis] = lo[axis] + 1.0f;
            lines.box(lo, hi, PlaneColours[axis]);
        }
}

void VolumeView::addMarkLines(Lines &lines)
{
    const glm::vec3 ext(gridExtent());
    if (const auto &sel = m_document->selection()) {
        // The voxel's box, and a cross through it along the three axes (a twentieth of the
        // grid each way): visible however small one voxel is on screen.
        const glm::vec3 c = glm::vec3(*sel) + 0.5f;
        const float arm = std::max(2.0f, 0.05f * std::max({ext.x, ext.y, ext.z}));
        lines.box(glm::vec3(*sel) - 0.05f, glm::vec3(*sel) + 1.05f, glm::vec4(1.0f, 0.9f, 0.1f, 1.0f));
        for (int axis = 0; axis < 3; ++axis) {
            glm::vec3 d(0.0f);
            d[axis] = arm;
            lines.line(c - d, c + d, glm::vec4(1.0f, 0.9f, 0.1f, 1.0f));
        }
    }
    // The selection's box, in the slices' amber (the slices show its cells).
    if (const auto b = m_document->selectedCells().bounds())
        lines.box(glm::vec3(b->first) - 0.03f, glm::vec3(b->second) + 1.03f, glm::vec4(1.0f, 0.78f, 0.16f, 1.0f));
    m_hoverDrawn = false;
    if (const auto &hov = m_document->hovered(); hov && m_tools->current()->editsVoxels() && m_hoverIsMine) {
        lines.box(glm::vec3(*hov) - 0.02f, glm::vec3(*hov) + 1.02f, glm::vec4(1.0f, 1.0f, 1.0f, 0.8f));
        m_hoverDrawn = true;
    }
    if (const auto corner = m_tools->current()->preview().corner)
        lines.box(glm::vec3(*corner) - 0.05f, glm::vec3(*corner) + 1.05f, glm::vec4(0.2f, 1.0f, 0.9f, 1.0f));
}

void VolumeView::drawLines(const glm::mat4 &vp, const Lines &lines, GLuint depthTexture)
{
    if (lines.data.empty())
        return;
    glEnable(GL_BLEND);
    // Blend colour only: the widget is composited with its alpha, which must stay opaque.
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    m_lineProgram.bind();
    glUniformMatrix4fv(m_lineProgram.uniformLocation("uViewProjection"), 1, GL_FALSE, glm::value_ptr(vp));
    glUniform1i(m_lineProgram.uniformLocation("uLayerDepth"), depthTexture ? 1 : 0);
    glUniform1i(m_lineProgram.uniformLocation("uDepth"), 1);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, depthTexture);
    glActiveTexture(GL_TEXTURE0);
    m_lineVao.bind();
    m_lineBuffer.bind();
    m_lineBuffer.allocate(lines.data.data(), int(lines.data.size() * sizeof(float)));
    glDrawArrays(GL_LINES, 0, GLsizei(lines.data.size() / 7));
    // The slice planes themselves, translucent.
    if (m_showPlanes && m_document->hasGrid()) {
        const glm::vec3 ext(gridExtent());
        std::vector<float> quad;
        for (int axis = 0; axis < 3; ++axis) {
            const float at = float(m_document->cursor()[axis]) + 0.5f;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const glm::vec4 c = PlaneColours[axis];
            for (auto [a, b] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}}) {
                glm::vec3 p;
                p[axis] = at;
                p[u] = a ? ext[u] : 0.0f;
                p[v] = b ? ext[v] : 0.0f;
                quad.insert(quad.end(), {p.x, p.y, p.z, c.r, c.g, c.b, 0.12f});
            }
        }
        glDepthMask(GL_FALSE);
        m_lineBuffer.allocate(quad.data(), int(quad.size() * sizeof(float)));
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(quad.size() / 7));
        glDepthMask(GL_TRUE);
    }
    m_lineVao.release();
    glDisable(GL_BLEND);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, 0);
    glActiveTexture(GL_TEXTURE0);
}

std::optional<glm::ivec3> VolumeView::pick(const QPoint &pos) const
{
    const auto hit = pickFace(pos);
    return hit ? std::optional<glm::ivec3>(hit->voxel) : std::nullopt;
}

std::optional<edit::Ray> VolumeView::rayAt(const QPointF &pos) const
{
    const glm::mat4 inv = glm::inverse(viewProjection());
    const float x = 2.0f * (float(pos.x()) + 0.5f) / float(std::max(1, width())) - 1.0f;
    const float y = 1.0f - 2.0f * (float(pos.y()) + 0.5f) / float(std::max(1, height()));
    glm::vec4 a = inv * glm::vec4(x, y, -1.0f, 1.0f), b = inv * glm::vec4(x, y, 1.0f, 1.0f);
    const glm::dvec3 origin = glm::dvec3(a) / double(a.w), far = glm::dvec3(b) / double(b.w);
    const glm::dvec3 dir = far - origin;
    const double len = glm::length(dir);
    if (!(len > 0.0))
        return std::nullopt;
    return edit::Ray{origin, dir / len, len};
}

std::optional<VolumeView::Hit> VolumeView::pickFace(const QPoint &pos, const std::unordered_set<std::uint64_t> *skip) const
{
    if (!m_document->hasGrid())
        return std::nullopt;
    const auto ray = rayAt(pos);
    return ray ? edit::castRay(m_document->grid(), *ray, skip) : std::nullopt;
}

QPointF VolumeView::project(const glm::ivec3 &v) const
{
    const glm::vec4 c = viewProjection() * glm::vec4(glm::vec3(v) + 0.5f, 1.0f);
    const glm::vec2 ndc = glm::vec2(c) / c.w;
    return QPointF((ndc.x + 1.0f) * 0.5f * float(width()), (1.0f - ndc.y) * 0.5f * float(height()));
}

ToolEvent VolumeView::toolEvent(const QPoint &pos, const QPoint &last, QMouseEvent *e) const
{
    ToolEvent t;
    t.view = ToolEvent::View::Volume;
    t.pos = pos;
    t.lastPos = last;
    // Where no voxel is under the mouse, the floor or a slice plane is (a new grid is drawn
    // on from there).
    if (m_showPlanes && m_document->hasGrid())
        t.planes = m_document->cursor();
    const auto ray = m_document->hasGrid() ? rayAt(pos) : std::nullopt;
    t.hit = ray ? edit::castRayOrFloor(m_document->grid(), *ray, m_document->upAxis(), m_tools->current()->passThrough(), t.planes) : std::nullopt;
    t.rayAt = [this](QPointF p) { return rayAt(p); };
    t.button = e->button();
    t.modifiers = e->modifiers();
    return t;
}

void VolumeView::mousePressEvent(QMouseEvent *e)
{
    m_lastPos = m_pressPos = e->position().toPoint();
    m_button = e->button();
    // With a tool, the left button applies it; Alt orbits and Shift pans with it as before
    // (but for a tool that reads Shift: a selection's Shift adds).
    const Qt::KeyboardModifiers navigate = m_tools->current()->takesShift() ? Qt::AltModifier : (Qt::AltModifier | Qt::ShiftModifier);
    if (e->button() == Qt::LeftButton && m_tools->current()->takesLeftButton() && !(e->modifiers() & navigate)) {
        m_button = Qt::NoButton; // the left button applies the tool instead of orbiting
        m_tooling = true;
        m_tools->press(toolEvent(m_pressPos, m_pressPos, e));
        return;
    }
    m_cameraMoved = true;
    m_interacting = true;
}

void VolumeView::mouseMoveEvent(QMouseEvent *e)
{
    const QPoint pos = e->position().toPoint();
    const QPoint d = pos - m_lastPos;
    const QPoint last = m_lastPos;
    m_lastPos = pos;
    if (m_tooling) {
        m_tools->move(toolEvent(pos, last, e));
    } else if ((m_button == Qt::LeftButton || m_button == Qt::RightButton) && !(e->modifiers() & Qt::ShiftModifier)) {
        orbit(-float(d.x()) * 0.4f, float(d.y()) * 0.4f);
        return;
    } else if (m_button == Qt::MiddleButton || m_button == Qt::RightButton || m_button == Qt::LeftButton) {
        const float yaw = glm::radians(m_yaw);
        const CameraAxes axes = cameraAxes();
        const glm::vec3 right = -std::sin(yaw) * axes.a + std::cos(yaw) * axes.b;
        const glm::vec3 up = axes.up;
        const float scale = m_distance / float(std::max(1, height()));
        m_target += (-float(d.x()) * right + float(d.y()) * up) * scale;
        requestFrame();
        return;
    }
    const ToolEvent t = toolEvent(pos, last, e);
    const std::optional<glm::ivec3> v = m_tools->current()->aim(t);
    m_settingHover = true;
    m_document->setHovered(v);
    m_settingHover = false;
    m_hoverIsMine = v.has_value();
    Q_EMIT voxelHovered(t.hitsVoxel() ? t.hit->voxel : glm::ivec3(0), t.hitsVoxel());
}

void VolumeView::mouseReleaseEvent(QMouseEvent *e)
{
    const QPoint pos = e->position().toPoint();
    if (m_tooling) {
        m_tooling = false;
        m_tools->release(toolEvent(pos, m_lastPos, e));
        return;
    }
    const bool click = (pos - m_pressPos).manhattanLength() < 4;
    m_button = Qt::NoButton;
    m_interacting = false;
    if (click && e->button() == Qt::LeftButton) {
        m_tools->click(toolEvent(pos, m_lastPos, e));
    }
    requestFrame();
}

void VolumeView::wheelEvent(QWheelEvent *e)
{
    m_cameraMoved = true;
    m_distance *= std::pow(0.9f, float(e->angleDelta().y()) / 120.0f);
    m_distance = std::clamp(m_distance, 1.0f, 1e6f);
    requestFrame();
}

void VolumeView::keyPressEvent(QKeyEvent *e)
{
    switch (e->key()) {
    case Qt::Key_F: frameAll(); break;
    case Qt::Key_Left: orbit(-5.0f, 0.0f); break;
    case Qt::Key_Right: orbit(5.0f, 0.0f); break;
    case Qt::Key_Up: orbit(0.0f, 5.0f); break;
    case Qt::Key_Down: orbit(0.0f, -5.0f); break;
    case Qt::Key_Plus: case Qt::Key_Equal: m_distance *= 0.9f; requestFrame(); break;
    case Qt::Key_Minus: m_distance /= 0.9f; requestFrame(); break;
    default: QWidget::keyPressEvent(e);
    }
}

} // namespace voxsmith
