#include "voxelize/gpuvoxelizer.h"

#include "voxelize/voxelizer.h"

#include <epoxy/gl.h>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <QFile>
#include <QHash>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <new>

static void initShaderResources() { Q_INIT_RESOURCE(shaders); }

namespace voxsmith {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr GLenum ConservativeNV = 0x9346;    // GL_CONSERVATIVE_RASTERIZATION_NV
constexpr GLenum ConservativeIntel = 0x83FE; // GL_CONSERVATIVE_RASTERIZATION_INTEL
constexpr std::size_t MaxTrianglesPerDraw = 1u << 18; // short draws keep driver watchdogs calm
constexpr std::int64_t AccumulatorBudget = std::int64_t(256) << 20;

QByteArray shaderSource(const char *name)
{
    initShaderResources();
    QFile f(QStringLiteral(":/shaders/") + QLatin1String(name));
    if (!f.open(QIODevice::ReadOnly))
        return {};
    return f.readAll();
}

/// The info log of a shader or a program (the GL calls differ, the dance does not).
template<typename GetIv, typename GetLog>
QString infoLog(GLuint object, GetIv getiv, GetLog getLog)
{
    GLint n = 0;
    getiv(object, GL_INFO_LOG_LENGTH, &n);
    QByteArray buf(std::max(n, 1), '\0');
    getLog(object, n, nullptr, buf.data());
    return QString::fromUtf8(buf);
}

GLuint compile(GLenum type, const QByteArray &source, QString &log)
{
    const GLuint s = glCreateShader(type);
    const char *src = source.constData();
    const GLint len = GLint(source.size());
    glShaderSource(s, 1, &src, &len);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        log = infoLog(s, glGetShaderiv, glGetShaderInfoLog);
        glDeleteShader(s);
        return 0;
    }
    return s;
}

GLuint link(std::initializer_list<GLuint> shaders, QString &log)
{
    const GLuint p = glCreateProgram();
    for (GLuint s : shaders)
        glAttachShader(p, s);
    glLinkProgram(p);
    for (GLuint s : shaders)
        glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        log = infoLog(p, glGetProgramiv, glGetProgramInfoLog);
        glDeleteProgram(p);
        return 0;
    }
    return p;
}

/// Saves the GL state the voxelizer changes and puts it back (the GUI shares its context).
class StateGuard
{
public:
    StateGuard()
    {
        glGetIntegerv(GL_VIEWPORT, m_viewport);
        glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &m_fbo);
        glGetIntegerv(GL_VERTEX_ARRAY_BINDING, &m_vao);
        glGetIntegerv(GL_CURRENT_PROGRAM, &m_program);
        m_depth = glIsEnabled(GL_DEPTH_TEST);
        m_cull = glIsEnabled(GL_CULL_FACE);
        m_blend = glIsEnabled(GL_BLEND);
        m_scissor = glIsEnabled(GL_SCISSOR_TEST);
    }
    ~StateGuard()
    {
        glViewport(m_viewport[0], m_viewport[1], m_viewport[2], m_viewport[3]);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(m_fbo));
        glBindVertexArray(GLuint(m_vao));
        glUseProgram(GLuint(m_program));
        auto set = [](GLenum cap, GLboolean on) { on ? glEnable(cap) : glDisable(cap); };
        set(GL_DEPTH_TEST, m_depth);
        set(GL_CULL_FACE, m_cull);
        set(GL_BLEND, m_blend);
        set(GL_SCISSOR_TEST, m_scissor);
    }

private:
    GLint m_viewport[4]{};
    GLint m_fbo = 0, m_vao = 0, m_program = 0;
    GLboolean m_depth = GL_FALSE, m_cull = GL_FALSE, m_blend = GL_FALSE, m_scissor = GL_FALSE;
};

/// Buffers of one voxelization, freed at the end of it.
struct Buffers
{
    std::vector<GLuint> buffers;
    std::vector<GLuint> textures;
    std::int64_t bytes = 0;
    ~Buffers()
    {
        if (!buffers.empty())
            glDeleteBuffers(GLsizei(buffers.size()), buffers.data());
        if (!textures.empty())
            glDeleteTextures(GLsizei(textures.size()), textures.data());
    }
    GLuint make(const void *data, std::int64_t size, GLbitfield flags = 0)
    {
        GLuint b = 0;
        glCreateBuffers(1, &b);
        glNamedBufferStorage(b, std::max<std::int64_t>(size, 16), data, flags);
        buffers.push_back(b);
        bytes += std::max<std::int64_t>(size, 16);
        return b;
    }
};

} // namespace

struct GpuVoxelizer::Impl
{
    bool queried = false;
    GLCapabilities caps;
    QHash<QString, GLuint> programs;
    GLuint compactProgram = 0;
    GLuint vao = 0, fbo = 0;
    GLuint timers[2] = {0, 0};

    ~Impl() = default;

    void release()
    {
        for (GLuint p : programs)
            glDeleteProgram(p);
        programs.clear();
        if (compactProgram)
            glDeleteProgram(compactProgram);
        if (vao)
            glDeleteVertexArrays(1, &vao);
        if (fbo)
            glDeleteFramebuffers(1, &fbo);
        if (timers[0])
            glDeleteQueries(2, timers);
        compactProgram = vao = fbo = timers[0] = timers[1] = 0;
    }

    Result<GLuint> program(const QString &defines)
    {
        if (auto it = programs.find(defines); it != programs.end())
            return it.value();
        const QByteArray header = "#version 450 core\n" + defines.toUtf8() + "\n#line 1\n";
        QString log;
        const GLuint vs = compile(GL_VERTEX_SHADER, header + shaderSource("voxelize.vert"), log);
        const GLuint gs = vs ? compile(GL_GEOMETRY_SHADER, header + shaderSource("voxelize.geom"), log) : 0;
        const GLuint fs = gs ? compile(GL_FRAGMENT_SHADER, header + shaderSource("voxelize.frag"), log) : 0;
        if (!fs) {
            if (vs)
                glDeleteShader(vs);
            if (gs)
                glDeleteShader(gs);
            return makeError(Error::Kind::Internal, QStringLiteral("voxelization shaders do not compile here: %1").arg(log.trimmed()));
        }
        const GLuint p = link({vs, gs, fs}, log);
        if (!p)
            return makeError(Error::Kind::Internal, QStringLiteral("voxelization shaders do not link here: %1").arg(log.trimmed()));
        programs.insert(defines, p);
        return p;
    }

    Result<GLuint> compact()
    {
        if (compactProgram)
            return compactProgram;
        QString log;
        const GLuint cs = compile(GL_COMPUTE_SHADER, "#version 450 core\n#line 1\n" + shaderSource("compact.comp"), log);
        if (!cs)
            return makeError(Error::Kind::Internal, QStringLiteral("compaction shader does not compile here: %1").arg(log.trimmed()));
        compactProgram = link({cs}, log);
        if (!compactProgram)
            return makeError(Error::Kind::Internal, QStringLiteral("compaction shader does not link here: %1").arg(log.trimmed()));
        return compactProgram;
    }
};

GpuVoxelizer::GpuVoxelizer() : d(std::make_unique<Impl>()) {}

GpuVoxelizer::~GpuVoxelizer() { releaseGL(); }

void GpuVoxelizer::releaseGL()
{
    if (d)
        d->release();
}

const GLCapabilities &GpuVoxelizer::capabilities()
{
    if (!d->queried) {
        d->caps = GLCapabilities::query();
        d->queried = true;
    }
    return d->caps;
}

Result<RasterMode> GpuVoxelizer::resolveRaster(RasterMode requested)
{
    const GLCapabilities &caps = capabilities();
    if (requested == RasterMode::Best)
        return caps.hasHardwareConservativeRaster() ? RasterMode::Hardware : RasterMode::Software;
    if (requested == RasterMode::Hardware && !caps.hasHardwareConservativeRaster())
        return makeError(Error::Kind::Unsupported, caps.hardwareRasterUnavailableReason());
    return requested;
}

Result<VoxelGrid> GpuVoxelizer::voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                         Interrupter &interrupter, VoxelizeStats *stats)
{
    return Voxelizer::frame(mesh, options, interrupter, stats, [this](const SurfaceJob &job) { return surface(job); });
}

/// @brief One surface pass, stage by stage: choose the brick, bin the triangles by brick,
/// upload, prepare the programs, then per brick draw, compact and read back.
struct GpuVoxelizer::Pass
{
    Pass(GpuVoxelizer &v, const SurfaceJob &j) : self(v), job(j) {}
    GpuVoxelizer &self;
    const SurfaceJob &job;
    const TriangleMesh &mesh = job.mesh;
    const VoxelizeOptions &options = job.options;
    const GridSpec &spec = job.spec;
    const GLCapabilities &caps = self.capabilities();
    const bool thin = options.voxels == VoxelMode::Thin;
    const bool accumulate = options.colour || options.normals;
    // Accumulator words per voxel: hits; + weight, RGBA sums, fallback; + normal sums.
    const int words = options.normals ? 10 : (accumulate ? 7 : 1);
    RasterMode raster = RasterMode::None;
    int brick = 0;
    std::int64_t brickVoxels = 0;
    glm::ivec3 bricks{0};
    std::size_t materials = 1;
    std::vector<double> positions;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> binned; // (brick * materials + material, triangle)
    Buffers buf;
    GLuint accBuf = 0, recBuf = 0;
    bool hasUvs = false, hasColours = false;
    std::vector<GLuint> textures;
    GLuint program = 0, compact = 0;
    GLenum conservativeCap = 0;
    std::vector<std::unique_ptr<VoxelBlock>> blocks;
    std::vector<std::uint32_t> records;
    std::vector<VoxelAttributes> dense = std::vector<VoxelAttributes>(VoxelBlock::Size);
    double gpuSeconds = 0.0, readbackSeconds = 0.0, buildSeconds = 0.0;
    std::uint64_t fragments = 0;
    int passes = 0;

    static GLint loc(GLuint prg, const char *name) { return glGetUniformLocation(prg, name); }

    Result<void> chooseBrick()
    {
        std::int64_t budget = std::min<std::int64_t>(AccumulatorBudget, caps.maxBufferBytes);
        if (caps.maxShaderStorageBlockSize > 0)
            budget = std::min<std::int64_t>(budget, caps.maxShaderStorageBlockSize);
        brick = self.m_forcedBrick;
        if (brick <= 0) {
            brick = 1024;
            while (brick > 8 && (std::int64_t(brick) * brick * brick * std::max<std::int64_t>(4 * words, 16) > budget
                                 || brick > caps.maxViewport[0] || brick > caps.maxViewport[1]))
                brick /= 2;
            // A grid smaller than a brick gets one brick of its own size: the dense path.
            const int longest = std::max({spec.dims.x, spec.dims.y, spec.dims.z});
            if (longest <= brick)
                brick = std::max(8, (longest + 7) / 8 * 8);
        }
        if (brick < 8 || brick % 8 != 0 || brick > 1024)
            return makeError(Error::Kind::Limit, QStringLiteral("brick size %1 is not a multiple of 8 from 8 to 1024").arg(brick));
        brickVoxels = std::int64_t(brick) * brick * brick;
        if (brickVoxels * std::max<std::int64_t>(4 * words, 16) > budget && self.m_forcedBrick <= 0)
            return makeError(Error::Kind::Limit, QStringLiteral("the GPU cannot hold even an 8^3 brick (shader storage limit %1 bytes)")
                                                     .arg(caps.maxShaderStorageBlockSize));
        self.m_lastBrick = brick;
        bricks = (spec.dims + brick - 1) / brick;
        return {};
    }

    /// Index-space positions in double precision, and triangles sorted by (brick, material).
    void bin()
    {
        const std::size_t nv = mesh.vertexCount(), nt = mesh.triangleCount();
        positions.resize(3 * nv);
        const double inv = 1.0 / spec.voxelSize;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto &r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                for (int k = 0; k < 3; ++k)
                    positions[3 * i + std::size_t(k)] = (double(mesh.positions()[i][k]) - spec.origin[k]) * inv;
        });
        materials = std::max<std::size_t>(1, mesh.materials().size());
        binned.reserve(nt + nt / 4);
        for (std::size_t t = 0; t < nt; ++t) {
            glm::dvec3 mn(1e300), mx(-1e300);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = mesh.indices()[3 * t + std::size_t(k)];
                const glm::dvec3 p(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
                mn = glm::min(mn, p), mx = glm::max(mx, p);
            }
            glm::ivec3 lo, hi;
            bool inside = true;
            for (int k = 0; k < 3; ++k) {
                const double l = std::clamp(std::floor(mn[k] - 1e-3), 0.0, double(spec.dims[k] - 1));
                const double h = std::clamp(std::floor(mx[k] + 1e-3), 0.0, double(spec.dims[k] - 1));
                inside &= mx[k] >= -1e-3 && mn[k] <= spec.dims[k] + 1e-3;
                lo[k] = int(l) / brick, hi[k] = int(h) / brick;
            }
            if (!inside)
                continue;
            const std::uint64_t mat = mesh.triangleMaterials().empty() ? 0 : std::min<std::uint64_t>(mesh.triangleMaterials()[t], materials - 1);
            for (int z = lo.z; z <= hi.z; ++z)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int x = lo.x; x <= hi.x; ++x) {
                        const std::uint64_t b = std::uint64_t(x) + std::uint64_t(bricks.x) * (std::uint64_t(y) + std::uint64_t(bricks.y) * std::uint64_t(z));
                        binned.emplace_back(b * materials + mat, std::uint32_t(t));
                    }
        }
        tbb::parallel_sort(binned.begin(), binned.end());
    }

    /// Mesh, triangle lists, textures, the brick's accumulator and record buffers.
    Result<void> upload()
    {
        std::vector<std::uint32_t> triangleList(binned.size());
        for (std::size_t i = 0; i < binned.size(); ++i)
            triangleList[i] = binned[i].second;
        const GLuint posBuf = buf.make(positions.data(), std::int64_t(positions.size() * sizeof(double)));
        const GLuint idxBuf = buf.make(mesh.indices().data(), std::int64_t(mesh.indices().size() * 4));
        const GLuint listBuf = buf.make(triangleList.data(), std::int64_t(triangleList.size() * 4));
        hasUvs = options.colour && !mesh.uvs().empty();
        hasColours = options.colour && !mesh.colours().empty();
        const GLuint uvBuf = hasUvs ? buf.make(mesh.uvs().data(), std::int64_t(mesh.uvs().size() * sizeof(glm::vec2))) : buf.make(nullptr, 16);
        const GLuint colBuf = hasColours ? buf.make(mesh.colours().data(), std::int64_t(mesh.colours().size() * sizeof(glm::vec4))) : buf.make(nullptr, 16);
        accBuf = buf.make(nullptr, brickVoxels * 4 * words, GL_DYNAMIC_STORAGE_BIT);
        const GLuint zero = 0;
        glClearNamedBufferData(accBuf, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        recBuf = buf.make(nullptr, 16 + brickVoxels * 16, GL_DYNAMIC_STORAGE_BIT);
        glClearNamedBufferSubData(recBuf, GL_R32UI, 0, 16, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        textures.assign(mesh.textures().size(), 0);
        if (options.colour) {
            for (std::size_t i = 0; i < mesh.textures().size(); ++i) {
                const Texture &t = mesh.textures()[i];
                if (t.isNull())
                    continue;
                GLuint tex = 0;
                glCreateTextures(GL_TEXTURE_2D, 1, &tex);
                glTextureStorage2D(tex, 1, GL_SRGB8_ALPHA8, t.width(), t.height());
                glTextureSubImage2D(tex, 0, 0, 0, t.width(), t.height(), GL_RGBA, GL_UNSIGNED_BYTE, t.texels().data());
                glTextureParameteri(tex, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
                glTextureParameteri(tex, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
                glTextureParameteri(tex, GL_TEXTURE_WRAP_S, GL_REPEAT);
                glTextureParameteri(tex, GL_TEXTURE_WRAP_T, GL_REPEAT);
                buf.textures.push_back(tex);
                buf.bytes += std::int64_t(t.width()) * t.height() * 4;
                textures[i] = tex;
            }
        }
        if (glGetError() == GL_OUT_OF_MEMORY)
            return makeError(Error::Kind::Limit, QStringLiteral("the GPU ran out of memory uploading the mesh (%1 MiB)").arg(buf.bytes >> 20));
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, posBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, idxBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, listBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, accBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, uvBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 5, colBuf);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, recBuf);
        return {};
    }

    /// The voxelize program for the raster mode, the compaction program, their uniforms,
    /// and the fixed-function state (conservative raster on where the hardware does it).
    Result<void> preparePrograms()
    {
        Impl &d = *self.d;
        if (!d.vao)
            glCreateVertexArrays(1, &d.vao);
        if (!d.fbo)
            glCreateFramebuffers(1, &d.fbo);
        if (!d.timers[0])
            glCreateQueries(GL_TIMESTAMP, 2, d.timers);
        glNamedFramebufferParameteri(d.fbo, GL_FRAMEBUFFER_DEFAULT_WIDTH, brick);
        glNamedFramebufferParameteri(d.fbo, GL_FRAMEBUFFER_DEFAULT_HEIGHT, brick);
        QString defines;
        if (thin)
            defines = QStringLiteral("#define VOXELS_THIN 1");
        else if (raster == RasterMode::None)
            defines = QStringLiteral("#define VOXELS_NONE 1");
        if (raster == RasterMode::Software)
            defines += QStringLiteral("\n#define RASTER_SOFTWARE 1");
        else if (raster == RasterMode::Hardware)
            defines += QStringLiteral("\n#define RASTER_HARDWARE 1");
        Result<GLuint> prog = d.program(defines);
        if (!prog)
            return prog.error();
        Result<GLuint> comp = d.compact();
        if (!comp)
            return comp.error();
        program = prog.value(), compact = comp.value();
        const GLuint p = program, cp = compact;
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, d.fbo);
        glBindVertexArray(d.vao);
        glViewport(0, 0, brick, brick);
        glDisable(GL_DEPTH_TEST);
        glDisable(GL_CULL_FACE);
        glDisable(GL_BLEND);
        glDisable(GL_SCISSOR_TEST);
        conservativeCap = caps.nvConservativeRaster ? ConservativeNV : ConservativeIntel;
        if (raster == RasterMode::Hardware)
            glEnable(conservativeCap);
        glProgramUniform1i(p, loc(p, "uBrickSize"), brick);
        GLint subpixelBits = 4; // the least the GL spec allows
        glGetIntegerv(GL_SUBPIXEL_BITS, &subpixelBits);
        glProgramUniform1f(p, loc(p, "uGrow"), 0.5f + 2.0f / float(1 << std::clamp(subpixelBits, 4, 16)));
        glProgramUniform1i(p, loc(p, "uAccumulate"), accumulate ? 1 : 0);
        glProgramUniform1i(p, loc(p, "uNormals"), options.normals ? 1 : 0);
        glProgramUniform1i(p, loc(p, "uHasUvs"), hasUvs ? 1 : 0);
        glProgramUniform1i(p, loc(p, "uHasColours"), hasColours ? 1 : 0);
        glProgramUniform1i(p, loc(p, "uTexture"), 0);
        glProgramUniform1i(cp, loc(cp, "uBrickSize"), brick);
        glProgramUniform1i(cp, loc(cp, "uWords"), words);
        glProgramUniform1i(cp, loc(cp, "uColour"), options.colour ? 1 : 0);
        glProgramUniform1i(cp, loc(cp, "uNormals"), options.normals ? 1 : 0);
        glProgramUniform1ui(cp, loc(cp, "uCapacity"), GLuint(brickVoxels));
        return {};
    }

    void endRaster()
    {
        if (raster == RasterMode::Hardware)
            glDisable(conservativeCap);
    }

    /// Draws the triangles binned[begin, end) (one brick, sorted by material) into the
    /// accumulator and compacts it into records, one per occupied voxel.
    void drawBrick(std::size_t begin, std::size_t end, const glm::ivec3 &origin)
    {
        Impl &d = *self.d;
        const GLuint p = program;
        const glm::ivec3 valid = glm::min(glm::ivec3(brick), spec.dims - origin);
        glProgramUniform3d(p, loc(p, "uBrickOrigin"), origin.x, origin.y, origin.z);
        glProgramUniform3i(p, loc(p, "uValid"), valid.x, valid.y, valid.z);
        glUseProgram(p);
        glQueryCounter(d.timers[0], GL_TIMESTAMP);
        for (int axis = thin ? 0 : -1; axis < (thin ? 3 : 0); ++axis) {
            glProgramUniform1i(p, loc(p, "uThinAxis"), axis);
            for (std::size_t run = begin; run < end;) {
                const std::uint64_t mat = binned[run].first % materials;
                std::size_t runEnd = run;
                while (runEnd < end && binned[runEnd].first % materials == mat)
                    ++runEnd;
                const Material &m = mesh.materials().empty() ? Material{} : mesh.materials()[std::size_t(mat)];
                const GLuint tex = m.texture >= 0 && std::size_t(m.texture) < textures.size() ? textures[std::size_t(m.texture)] : 0;
                const glm::vec4 mc = options.colour ? m.baseColour : glm::vec4(1.0f);
                glProgramUniform4f(p, loc(p, "uMaterialColour"), mc.r, mc.g, mc.b, mc.a);
                glProgramUniform1i(p, loc(p, "uHasTexture"), tex && hasUvs ? 1 : 0);
                glBindTextureUnit(0, tex);
                for (std::size_t first = run; first < runEnd; first += MaxTrianglesPerDraw) {
                    const std::size_t count = std::min(MaxTrianglesPerDraw, runEnd - first);
                    glDrawArrays(GL_TRIANGLES, GLint(3 * first), GLsizei(3 * count));
                }
                run = runEnd;
            }
        }
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        glUseProgram(compact);
        glDispatchCompute(GLuint(brick / 8), GLuint(brick / 8), GLuint(brick / 8));
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
        glQueryCounter(d.timers[1], GL_TIMESTAMP);
        ++passes;
    }

    /// Reads the brick's records back and packs them into 8^3 blocks.
    Result<void> readBrick(const glm::ivec3 &origin, Clock::time_point drawn)
    {
        Impl &d = *self.d;
        glFinish(); // the readback below waits anyway; this splits GPU time from transfer time
        const auto tr = Clock::now();
        GLuint count = 0;
        glGetNamedBufferSubData(recBuf, 0, 4, &count);
        if (glGetError() == GL_OUT_OF_MEMORY)
            return makeError(Error::Kind::Limit, QStringLiteral("the GPU ran out of memory at brick %1x%1x%1").arg(brick));
        if (std::int64_t(count) > brickVoxels)
            return makeError(Error::Kind::Internal, QStringLiteral("brick record buffer overflow (%1 > %2)").arg(count).arg(brickVoxels));
        records.resize(std::size_t(count) * 4);
        if (count)
            glGetNamedBufferSubData(recBuf, 16, GLsizeiptr(count) * 16, records.data());
        const GLuint zero = 0;
        glClearNamedBufferSubData(recBuf, GL_R32UI, 0, 16, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
        // GPU time from timestamps; software drivers report nonsense there, so anything
        // beyond the wall time of the brick falls back to that wall time.
        GLuint64 t0ns = 0, t1ns = 0;
        glGetQueryObjectui64v(d.timers[0], GL_QUERY_RESULT, &t0ns);
        glGetQueryObjectui64v(d.timers[1], GL_QUERY_RESULT, &t1ns);
        const double wall = std::chrono::duration<double>(tr - drawn).count();
        const double gpu = t1ns > t0ns ? double(t1ns - t0ns) * 1e-9 : -1.0;
        gpuSeconds += gpu > 0.0 && gpu <= wall + 1e-3 ? gpu : wall;
        readbackSeconds += secondsSince(tr);

        // Records of one 8^3 block are contiguous (one work group each).
        const auto tb = Clock::now();
        constexpr std::uint32_t LocalBits = (7u) | (7u << 10) | (7u << 20);
        std::size_t i = 0;
        while (i < count) {
            const std::uint32_t key = records[4 * i] & ~LocalBits;
            VoxelBlock::Mask mask{};
            const glm::ivec3 local0(int(key & 1023u), int((key >> 10) & 1023u), int((key >> 20) & 1023u));
            for (; i < count && (records[4 * i] & ~LocalBits) == key; ++i) {
                const std::uint32_t *r = &records[4 * i];
                const glm::ivec3 l(int(r[0] & 1023u), int((r[0] >> 10) & 1023u), int((r[0] >> 20) & 1023u));
                const int off = VoxelBlock::offsetOf(l);
                mask[std::size_t(off >> 6)] |= std::uint64_t(1) << (off & 63);
                VoxelAttributes &a = dense[std::size_t(off)];
                a.samples = r[1];
                a.colour = Rgba8{std::uint8_t(r[2]), std::uint8_t(r[2] >> 8), std::uint8_t(r[2] >> 16), std::uint8_t(r[2] >> 24)};
                a.normal = r[3];
                fragments += r[1];
            }
            auto block = std::make_unique<VoxelBlock>(origin + local0);
            block->assign(mask, dense.data());
            blocks.push_back(std::move(block));
        }
        buildSeconds += secondsSince(tb);
        return {};
    }

    Result<SurfaceVoxels> run()
    {
        const auto t0 = Clock::now();
        if (options.colour && options.colourMode == ColourMode::Dominant)
            return makeError(Error::Kind::Unsupported, QStringLiteral("dominant colours are computed by the CPU backend only; "
                                                                      "choose the CPU backend or mean colours"));
        if (!caps.isAtLeast45())
            return makeError(Error::Kind::Unsupported, QStringLiteral("the GPU backend needs OpenGL 4.5; %1 offers %2.%3")
                                                           .arg(caps.renderer).arg(caps.major).arg(caps.minor));
        if (!thin) {
            Result<RasterMode> r = self.resolveRaster(options.raster);
            if (!r)
                return r.error();
            raster = r.value();
        }
        if (Result<void> e = chooseBrick(); !e)
            return e.error();
        const InterrupterScope scope(job.interrupter, "Voxelizing on the GPU");
        bin();
        StateGuard guard;
        while (glGetError() != GL_NO_ERROR) {}
        if (Result<void> e = upload(); !e)
            return e.error();
        if (Result<void> e = preparePrograms(); !e)
            return e.error();
        const double setupSeconds = secondsSince(t0);
        std::size_t done = 0;
        for (std::size_t begin = 0; begin < binned.size();) {
            const std::uint64_t brickIndex = binned[begin].first / materials;
            std::size_t end = begin;
            while (end < binned.size() && binned[end].first / materials == brickIndex)
                ++end;
            const glm::ivec3 bc(int(brickIndex % std::uint64_t(bricks.x)), int((brickIndex / std::uint64_t(bricks.x)) % std::uint64_t(bricks.y)),
                                int(brickIndex / (std::uint64_t(bricks.x) * std::uint64_t(bricks.y))));
            const glm::ivec3 origin = bc * brick;
            const auto drawn = Clock::now();
            drawBrick(begin, end, origin);
            if (Result<void> e = readBrick(origin, drawn); !e) {
                endRaster();
                return e.error();
            }
            done += end - begin;
            begin = end;
            if (job.interrupter.wasInterrupted(int(100 * done / std::max<std::size_t>(1, binned.size())))) {
                endRaster();
                const GLuint zero = 0;
                glClearNamedBufferData(accBuf, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
                return makeError(Error::Kind::Cancelled, QStringLiteral("voxelization was cancelled"));
            }
        }
        endRaster();
        if (const GLenum e = glGetError(); e != GL_NO_ERROR)
            return makeError(e == GL_OUT_OF_MEMORY ? Error::Kind::Limit : Error::Kind::Internal,
                             QStringLiteral("OpenGL error 0x%1 while voxelizing").arg(e, 0, 16));
        SurfaceVoxels out;
        out.blocks = std::move(blocks);
        out.metadata[GridMetadata::Backend] = QStringLiteral("gpu");
        // Thin voxels are plain rasterization along all three axes: raster mode "none".
        out.metadata[GridMetadata::Raster] = toString(thin ? RasterMode::None : raster);
        out.metadata[GridMetadata::Renderer] = caps.renderer;
        if (VoxelizeStats *stats = job.stats) {
            stats->backend = QStringLiteral("gpu");
            stats->raster = out.metadata.value(GridMetadata::Raster);
            stats->setupSeconds = setupSeconds;
            stats->voxelizeSeconds = gpuSeconds;
            stats->readbackSeconds = readbackSeconds;
            stats->buildSeconds = buildSeconds;
            stats->fragments = fragments;
            stats->peakGpuBytes = std::uint64_t(buf.bytes);
            stats->passes = passes;
        }
        return out;
    }
};

Result<SurfaceVoxels> GpuVoxelizer::surface(const SurfaceJob &job)
{
    Pass pass(*this, job);
    return pass.run();
}

} // namespace voxsmith
