#include "document/document.h"

#include "document/commands.h"
#include "backgroundtask.h"

#include <QFileInfo>

#include <glm/common.hpp>

#include <algorithm>

#include <cstdlib>
#include <unordered_set>
#include <utility>

namespace voxsmith {

Document::Document(QObject *parent) : QObject(parent)
{
    m_layers.push_back(Layer{m_nextLayerId++, tr("Layer 1"), true, false, std::make_shared<VoxelGrid>(), QString()});
    m_shown = m_layers.front().grid;
    // Any step, undo or redo but the floating paste's own places it.
    connect(&m_undo, &QUndoStack::indexChanged, this, [this] {
        if (!m_floatingStep && m_floating) {
            m_floating.reset();
            const auto b = m_cells.bounds(); // the status line says it floats no more
            Q_EMIT changed(Change::Selection, b ? b->first : glm::ivec3(0), b ? b->second : glm::ivec3(0));
        }
    });
}

void Document::setMesh(std::shared_ptr<const TriangleMesh> mesh, const QString &source, const QString &meshPath,
                       const QStringList &loadNotes)
{
    m_mesh = std::move(mesh);
    resetLayers(VoxelGrid());
    m_fromMesh = false;
    m_source = source;
    m_meshPath = meshPath;
    m_loadNotes = loadNotes;
    setFilePath(QString());
    m_selection.reset();
    m_cells.clear();
    m_hovered.reset();
    Q_EMIT layersChanged();
    Q_EMIT changed(Change::Mesh, {}, {});
}

void Document::resetLayers(VoxelGrid grid)
{
    // The old grids are freed on another thread (a big grid takes a while to free); the undo
    // steps that share them go first.
    m_undo.clear();
    std::vector<Layer> old = std::exchange(m_layers, {});
    m_shown.reset();
    freeElsewhere(std::move(old));
    m_nextLayerId = 1;
    m_layers.push_back(Layer{m_nextLayerId++, tr("Layer 1"), true, false, std::make_shared<VoxelGrid>(std::move(grid)), QString()});
    m_current = 0;
    m_shown = m_layers.front().grid;
    m_composed = false;
    m_dimmed.reset();
}

void Document::setVoxelization(VoxelGrid grid, const VoxelizeOptions &options)
{
    m_options = options;
    replaceGrid(std::move(grid), QString(), true);
}

void Document::setOrigin(const QString &meshPath, const QStringList &loadNotes)
{
    m_meshPath = meshPath;
    m_loadNotes = loadNotes;
}

void Document::setGrid(VoxelGrid grid, const QString &source) { replaceGrid(std::move(grid), source, false); }

void Document::replaceGrid(VoxelGrid grid, const QString &source, bool fromMesh)
{
    resetLayers(std::move(grid));
    tookNewGrid(source, fromMesh);
}

void Document::setLayers(std::vector<VoxelGrid> grids, const std::vector<LayerFile> &layers, int current, const QString &source)
{
    resetLayers(std::move(grids.front()));
    m_layers.front().name = layers.front().name;
    m_layers.front().visible = layers.front().visible;
    m_layers.front().locked = layers.front().locked;
    m_layers.front().meshPath = layers.front().source;
    for (std::size_t i = 1; i < grids.size() && i < layers.size(); ++i)
        m_layers.push_back(Layer{m_nextLayerId++, layers[i].name, layers[i].visible, layers[i].locked, std::make_shared<VoxelGrid>(std::move(grids[i])),
                                 layers[i].source});
    m_current = std::clamp(current, 0, layerCount() - 1);
    refreshShown(std::nullopt);
    tookNewGrid(source, false);
}

void Document::tookNewGrid(const QString &source, bool fromMesh)
{
    m_fromMesh = fromMesh; // before changed(): listeners see what the new grid is
    if (!source.isEmpty()) {
        m_source = source;
        m_mesh.reset(); // a loaded .vdb has no mesh
        setFilePath(QString()); // until the caller says it is a document's file
    }
    m_selection.reset();
    m_cells.clear();
    m_hovered.reset();
    m_cursor = glm::max(m_shown->spec().dims / 2, glm::ivec3(0));
    m_stroke = 0;
    Q_EMIT layersChanged();
    Q_EMIT changed(Change::Grid, {}, {});
}

void Document::setFilePath(const QString &path)
{
    if (path == m_filePath)
        return;
    m_filePath = path;
    Q_EMIT filePathChanged();
}

QString Document::displayName() const
{
    if (!m_filePath.isEmpty())
        return QFileInfo(m_filePath).fileName();
    if (!m_source.isEmpty())
        return QFileInfo(m_source).fileName();
    return tr("Untitled");
}

void Document::setUpAxis(int axis)
{
    axis = axis == 2 ? 2 : 1;
    if (axis == m_upAxis)
        return;
    m_upAxis = axis;
    Q_EMIT upAxisChanged(axis);
}

void Document::attachMesh(std::shared_ptr<const TriangleMesh> mesh)
{
    m_mesh = std::move(mesh);
    Q_EMIT changed(Change::Mesh, {}, {});
}

void Document::select(const std::optional<glm::ivec3> &voxel)
{
    if (voxel == m_selection)
        return;
    m_selection = voxel;
    Q_EMIT changed(Change::Selection, voxel.value_or(glm::ivec3(0)), voxel.value_or(glm::ivec3(0)));
}

void Document::setCursor(const glm::ivec3 &voxel)
{
    const glm::ivec3 c = glm::clamp(voxel, glm::ivec3(0), glm::max(grid().spec().dims - 1, glm::ivec3(0)));
    if (c == m_cursor)
        return;
    m_cursor = c;
    Q_EMIT changed(Change::Cursor, c, c);
}

void Document::setHovered(const std::optional<glm::ivec3> &voxel)
{
    const std::optional<glm::ivec3> v = voxel && grid().spec().contains(*voxel) ? voxel : std::nullopt;
    if (v == m_hovered)
        return;
    m_hovered = v;
    Q_EMIT changed(Change::Hover, v.value_or(glm::ivec3(0)), v.value_or(glm::ivec3(0)));
}

int Document::editCount() const
{
    const int clean = m_undo.cleanIndex();
    return clean < 0 ? m_undo.index() : std::abs(m_undo.index() - clean); // -1: that state was undone and overwritten
}

void Document::beginStroke()
{
    m_stroke = ++m_strokeSerial;
    Q_EMIT strokeChanged(true);
}

void Document::endStroke()
{
    if (m_stroke == 0)
        return;
    m_stroke = 0;
    Q_EMIT strokeChanged(false);
}

std::size_t Document::addVoxels(const std::vector<glm::ivec3> &voxels, Rgba8 colour)
{
    return edit(Mode::Add, voxels, colour, tr("Pencil"));
}

std::size_t Document::addShape(const std::vector<glm::ivec3> &voxels, Rgba8 colour, const QString &name)
{
    return edit(Mode::Add, voxels, colour, name);
}

std::size_t Document::eraseVoxels(const std::vector<glm::ivec3> &voxels) { return edit(Mode::Erase, voxels, {}, tr("Erase")); }

std::size_t Document::paintVoxels(const std::vector<glm::ivec3> &voxels, Rgba8 colour)
{
    return edit(Mode::Paint, voxels, colour, tr("Paint"));
}

std::size_t Document::editBox(Mode mode, const glm::ivec3 &a, const glm::ivec3 &b, Rgba8 colour)
{
    const QString name = mode == Mode::Add ? tr("Box") : mode == Mode::Erase ? tr("Box Erase") : tr("Box Paint");
    return edit(mode, edit::box(a, b, work().spec().dims), colour, name, true);
}

std::size_t Document::floodFill(const glm::ivec3 &seed, const edit::FloodOptions &options, Mode mode, Rgba8 colour)
{
    if (mode == Mode::Add)
        mode = Mode::Paint; // a fill covers voxels that exist
    return edit(mode, edit::floodFill(work(), seed, options), colour, mode == Mode::Erase ? tr("Fill Erase") : tr("Fill"), true);
}

std::size_t Document::deleteVoxel(const glm::ivec3 &voxel) { return edit(Mode::Erase, {voxel}, {}, tr("Delete Voxel")); }

std::size_t Document::putVoxels(const std::vector<std::pair<glm::ivec3, std::optional<VoxelAttributes>>> &voxels, const QString &name)
{
    if (!hasGrid() || isLocked())
        return 0;
    std::vector<VoxelChange> changes;
    VoxelGrid::Accessor acc = work().accessor();
    for (const auto &[p, to] : voxels) {
        if (!work().spec().contains(p))
            continue;
        const VoxelAttributes *now = acc.find(p);
        const std::optional<VoxelAttributes> before = now ? std::optional<VoxelAttributes>(*now) : std::nullopt;
        if (before != to)
            changes.push_back({p, before, to});
    }
    if (changes.empty())
        return 0;
    const std::size_t n = changes.size();
    m_undo.push(new SetVoxelsCommand(this, std::move(changes), name, m_stroke, false));
    return n;
}

std::size_t Document::edit(Mode mode, const std::vector<glm::ivec3> &voxels, Rgba8 colour, const QString &name, bool unique)
{
    if (!hasGrid() || voxels.empty() || isLocked())
        return 0;
    std::vector<VoxelChange> changes;
    changes.reserve(voxels.size());
    std::unordered_set<std::uint64_t> seen;
    const bool dedupe = !unique && voxels.size() > 1;
    VoxelGrid::Accessor acc = work().accessor();
    for (const glm::ivec3 &p : voxels) {
        if (!work().spec().contains(p) || (dedupe && !seen.insert(edit::key(p)).second))
            continue;
        const VoxelAttributes *a = acc.find(p);
        switch (mode) {
        case Mode::Add:
            if (!a)
                changes.push_back({p, std::nullopt, VoxelAttributes{colour, VoxelAttributes::NoNormal, 0}});
            break;
        case Mode::Erase:
            if (a)
                changes.push_back({p, *a, std::nullopt});
            break;
        case Mode::Paint:
            if (a && !(a->colour == colour && work().hasColour())) {
                VoxelAttributes b = *a;
                b.colour = colour;
                changes.push_back({p, *a, b});
            }
            break;
        }
    }
    if (changes.empty())
        return 0;
    const std::size_t n = changes.size();
    const bool turnsColourOn = mode != Mode::Erase && !work().hasColour();
    m_undo.push(new SetVoxelsCommand(this, std::move(changes), name, m_stroke, turnsColourOn));
    return n;
}

void Document::applyVoxels(int layer, const std::vector<VoxelChange> &changes, bool after)
{
    if (changes.empty())
        return;
    glm::ivec3 lo(0x7fffffff), hi(-0x7fffffff);
    Layer &l = layerById(layer);
    VoxelGrid::Accessor acc = l.grid->accessor();
    for (const VoxelChange &c : changes) {
        const std::optional<VoxelAttributes> &a = after ? c.after : c.before;
        if (a)
            acc.setVoxel(c.voxel, *a);
        else
            acc.clearVoxel(c.voxel);
        lo = glm::min(lo, c.voxel);
        hi = glm::max(hi, c.voxel);
    }
    layerChanged(l, lo, hi);
}

} // namespace voxsmith
