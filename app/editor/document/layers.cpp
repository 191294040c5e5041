// The document's layers: each a grid on the one voxel grid, the views shown their composite.
// Layer operations are LayersCommand steps that swap one list of layers for another (the
// grids shared between them); edits find their layer by id.
#include "document/document.h"

#include "document/commands.h"

#include <glm/common.hpp>

#include <algorithm>
#include <unordered_set>

namespace voxsmith {

QString Document::lockReason() const
{
    if (!m_locked.isEmpty())
        return m_locked;
    const Layer &l = m_layers[std::size_t(m_current)];
    if (l.locked)
        return tr("The layer \u201c%1\u201d is locked: unlock it in the Layers panel to edit it.").arg(l.name);
    if (!l.visible)
        return tr("The layer \u201c%1\u201d is hidden: show it in the Layers panel to edit it.").arg(l.name);
    return {};
}

Result<void> Document::editable(bool wholeModel) const
{
    if (!wholeModel) {
        if (const QString why = lockReason(); !why.isEmpty())
            return makeError(Error::Kind::Input, why);
        return {};
    }
    if (!m_locked.isEmpty())
        return makeError(Error::Kind::Input, m_locked);
    for (const Layer &l : m_layers)
        if (l.locked)
            return makeError(Error::Kind::Input, tr("The layer \u201c%1\u201d is locked, and this changes every layer: unlock it in the Layers panel first.").arg(l.name));
    return {};
}

Layer &Document::layerById(int id)
{
    const auto it = std::find_if(m_layers.begin(), m_layers.end(), [id](const Layer &l) { return l.id == id; });
    Q_ASSERT(it != m_layers.end()); // undo steps run in order: their layer is there
    return *it;
}

void Document::setHasColour(int layer, bool on)
{
    layerById(layer).grid->setHasColour(on);
    if (m_composed)
        m_shown->setHasColour(std::any_of(m_layers.begin(), m_layers.end(), [](const Layer &l) { return l.visible && l.grid->hasColour(); }));
}

namespace {
/// The origins of the blocks within @p lo .. @p hi that any of @p grids may hold: counted out
/// where the region is small, else taken from the blocks the grids have.
std::vector<glm::ivec3> blocksMeeting(const glm::ivec3 &lo, const glm::ivec3 &hi, const std::vector<const VoxelGrid *> &grids)
{
    const glm::ivec3 blo = VoxelBlock::originOf(glm::max(lo, glm::ivec3(0))), bhi = VoxelBlock::originOf(glm::max(hi, glm::ivec3(0)));
    const glm::i64vec3 n = (glm::i64vec3(bhi) - glm::i64vec3(blo)) / std::int64_t(VoxelBlock::Dim) + std::int64_t(1);
    std::size_t existing = 0;
    for (const VoxelGrid *g : grids)
        existing += g->blockCount();
    std::vector<glm::ivec3> origins;
    if (std::uint64_t(n.x * n.y * n.z) <= existing) {
        for (int x = blo.x; x <= bhi.x; x += VoxelBlock::Dim)
            for (int y = blo.y; y <= bhi.y; y += VoxelBlock::Dim)
                for (int z = blo.z; z <= bhi.z; z += VoxelBlock::Dim)
                    origins.emplace_back(x, y, z);
        return origins;
    }
    std::unordered_set<std::uint64_t> seen;
    for (const VoxelGrid *g : grids)
        for (const auto &b : g->blocks()) {
            const glm::ivec3 o = b->origin();
            if (glm::all(glm::greaterThanEqual(o, blo)) && glm::all(glm::lessThanEqual(o, bhi)) && seen.insert(edit::key(o)).second)
                origins.push_back(o);
        }
    return origins;
}
} // namespace

void Document::layerChanged(const Layer &layer, const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    if (layer.grid != m_shown || m_composed)
        refreshShown(std::pair(lo, hi));
    else
        refreshDimmed(std::pair(lo, hi));
    Q_EMIT changed(Change::Voxels, lo, hi);
}

void Document::setDimOtherLayers(bool on)
{
    if (on == m_dimOthers)
        return;
    m_dimOthers = on;
    refreshDimmed(std::nullopt);
    if (hasGrid())
        Q_EMIT changed(Change::Voxels, glm::ivec3(0), grid().spec().dims - 1);
}

namespace {
/// A voxel of another layer as the views show it with the others dimmed: faded toward grey.
Rgba8 dimmed(Rgba8 c)
{
    auto fade = [](std::uint8_t v) { return std::uint8_t((int(v) * 3 + 150 * 7) / 10); };
    return Rgba8{fade(c.r), fade(c.g), fade(c.b), c.a};
}
} // namespace

void Document::refreshDimmed(const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region)
{
    // Nothing to dim: the option off, one layer, or only the current layer's voxels shown.
    const Layer &current = m_layers[std::size_t(m_current)];
    if (!m_dimOthers || layerCount() < 2 || (m_shown == current.grid && !m_composed)) {
        m_dimmed.reset();
        return;
    }
    const VoxelGrid &shown = *m_shown;
    const bool whole = !region || !m_dimmed || m_dimmed->spec().dims != shown.spec().dims || m_dimmed->spec().origin != shown.spec().origin;
    if (whole) {
        m_dimmed = std::make_unique<VoxelGrid>(shown.emptyLike(shown.spec()));
        m_dimmed->metadata() = shown.metadata();
    }
    m_dimmed->setHasColour(true);
    m_dimmed->setHasNormals(shown.hasNormals());
    // The layers above the current one: where one shows a voxel, the current one's is hidden.
    std::vector<const VoxelGrid *> above;
    for (int i = m_current + 1; i < layerCount(); ++i)
        if (m_layers[std::size_t(i)].visible)
            above.push_back(m_layers[std::size_t(i)].grid.get());
    const VoxelGrid *own = current.visible ? current.grid.get() : nullptr;
    const glm::ivec3 lo = whole ? glm::ivec3(0) : glm::max(region->first, glm::ivec3(0));
    const glm::ivec3 hi = whole ? shown.spec().dims - 1 : region->second;
    if (glm::any(glm::lessThan(hi, lo)))
        return;
    auto redo = [&](const glm::ivec3 &o) {
        const VoxelBlock *from = shown.findBlock(o);
        std::unique_ptr<VoxelBlock> block;
        if (from) {
            block = std::make_unique<VoxelBlock>(*from);
            const VoxelBlock *mine = own ? own->findBlock(o) : nullptr;
            std::vector<const VoxelBlock *> over;
            for (const VoxelGrid *g : above)
                if (const VoxelBlock *b = g->findBlock(o))
                    over.push_back(b);
            from->forEachOn([&](int offset, const VoxelAttributes &a) {
                const bool isOwn = mine && mine->isOn(offset) &&
                                   std::none_of(over.begin(), over.end(), [offset](const VoxelBlock *b) { return b->isOn(offset); });
                if (!isOwn) {
                    VoxelAttributes d = a;
                    d.colour = dimmed(shown.hasColour() ? a.colour : Rgba8{200, 200, 200, 255});
                    block->set(offset, d);
                } else if (!shown.hasColour()) {
                    VoxelAttributes d = a;
                    d.colour = Rgba8{200, 200, 200, 255};
                    block->set(offset, d);
                }
            });
        }
        if (block || m_dimmed->findBlock(o))
            m_dimmed->exchangeBlock(o, std::move(block));
    };
    if (whole) {
        for (const auto &b : shown.blocks())
            redo(b->origin());
        m_dimmed->sortBlocks();
        return;
    }
    for (const glm::ivec3 &o : blocksMeeting(lo, hi, {&shown, m_dimmed.get()}))
        redo(o);
}

void Document::refreshShown(const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region)
{
    // A layer shown alone is shown as it is: the visible one that holds voxels, else the
    // current one where it is visible.
    std::shared_ptr<VoxelGrid> alone;
    int full = 0;
    for (const Layer &l : m_layers)
        if (l.visible && !l.grid->isEmpty()) {
            alone = l.grid;
            ++full;
        }
    if (full == 0 && m_layers[std::size_t(m_current)].visible)
        alone = m_layers[std::size_t(m_current)].grid;
    if (full <= 1 && alone) {
        m_shown = alone;
        m_composed = false;
        refreshDimmed(std::nullopt);
        return;
    }
    const VoxelGrid &bottom = *m_layers.front().grid;
    if (!m_composed || !region || m_shown->spec().dims != bottom.spec().dims || m_shown->spec().origin != bottom.spec().origin) {
        m_shown = std::make_shared<VoxelGrid>(bottom.emptyLike(bottom.spec()));
        m_shown->metadata() = bottom.metadata();
        m_composed = true;
        composeBlocks(glm::ivec3(0), bottom.spec().dims - 1);
        m_shown->sortBlocks();
        refreshDimmed(std::nullopt);
        return;
    }
    composeBlocks(region->first, region->second);
    refreshDimmed(region);
}

void Document::composeBlocks(const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    if (glm::any(glm::lessThan(hi, lo)))
        return;
    VoxelGrid &shown = *m_shown;
    std::vector<const VoxelGrid *> visible;
    for (const Layer &l : m_layers)
        if (l.visible)
            visible.push_back(l.grid.get());
    std::vector<const VoxelGrid *> all = visible;
    all.push_back(&shown);
    const std::vector<glm::ivec3> origins = blocksMeeting(lo, hi, all);
    // Each block bottom to top: the upper layer's voxel wins.
    bool colour = false, normals = false;
    for (const VoxelGrid *g : visible) {
        colour = colour || g->hasColour();
        normals = normals || g->hasNormals();
    }
    for (const glm::ivec3 &o : origins) {
        std::unique_ptr<VoxelBlock> block;
        for (const VoxelGrid *g : visible)
            if (const VoxelBlock *b = g->findBlock(o)) {
                if (!block)
                    block = std::make_unique<VoxelBlock>(*b);
                else
                    b->forEachOn([&](int offset, const VoxelAttributes &a) { block->set(offset, a); });
            }
        if (block || shown.findBlock(o))
            shown.exchangeBlock(o, std::move(block));
    }
    shown.setHasColour(colour);
    shown.setHasNormals(normals);
}

std::optional<int> Document::layerAt(const glm::ivec3 &voxel) const
{
    for (int i = layerCount() - 1; i >= 0; --i)
        if (m_layers[std::size_t(i)].visible && m_layers[std::size_t(i)].grid->isOn(voxel))
            return i;
    return std::nullopt;
}

void Document::setCurrentLayer(int index)
{
    index = std::clamp(index, 0, layerCount() - 1);
    if (index == m_current)
        return;
    m_current = index;
    m_floating.reset(); // a floating paste belongs to the layer it was pasted in
    Q_EMIT layersChanged();
    if (m_dimOthers && hasGrid()) { // another layer stands out now
        refreshDimmed(std::nullopt);
        Q_EMIT changed(Change::Voxels, glm::ivec3(0), grid().spec().dims - 1);
    }
}

void Document::applyLayers(const std::vector<Layer> &layers, int current, const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region)
{
    m_layers = layers;
    m_current = std::clamp(current, 0, layerCount() - 1);
    // Nothing shown changes without a region (a rename, a lock, an empty layer): what is shown
    // may become another layer's grid, with the same voxels.
    refreshShown(region ? region : std::optional(std::pair(glm::ivec3(0), glm::ivec3(-1))));
    Q_EMIT layersChanged();
    if (region)
        Q_EMIT changed(Change::Voxels, region->first, region->second);
}

void Document::pushLayers(std::vector<Layer> after, int current, const QString &name)
{
    m_undo.push(new LayersCommand(this, m_layers, m_current, std::move(after), current, name));
}

void Document::pushWholeModel(const std::function<VoxelGrid(const VoxelGrid &)> &f, const QString &name)
{
    std::vector<std::pair<int, VoxelGrid>> others;
    others.reserve(m_layers.size());
    for (const Layer &l : m_layers)
        others.emplace_back(l.id, f(*l.grid));
    m_undo.push(new SwapGridCommand(this, std::move(others), name));
}

QString Document::freeLayerName() const
{
    for (int n = layerCount() + 1;; ++n) {
        const QString name = tr("Layer %1").arg(n);
        if (std::none_of(m_layers.begin(), m_layers.end(), [&](const Layer &l) { return l.name == name; }))
            return name;
    }
}

void Document::addLayer(const QString &name)
{
    if (!hasGrid())
        return;
    const VoxelGrid &like = work();
    auto grid = std::make_shared<VoxelGrid>(like.emptyLike(like.spec()));
    grid->setHasColour(true);
    std::vector<Layer> after = m_layers;
    after.insert(after.begin() + m_current + 1, Layer{m_nextLayerId++, name.isEmpty() ? freeLayerName() : name, true, false, std::move(grid), QString()});
    pushLayers(std::move(after), m_current + 1, tr("Add Layer"));
}

bool Document::deleteLayer(int index)
{
    if (layerCount() <= 1 || index < 0 || index >= layerCount())
        return false;
    std::vector<Layer> after = m_layers;
    after.erase(after.begin() + index);
    pushLayers(std::move(after), std::min(index, layerCount() - 2), tr("Delete Layer"));
    return true;
}

void Document::duplicateLayer(int index)
{
    if (index < 0 || index >= layerCount())
        return;
    const Layer &l = m_layers[std::size_t(index)];
    std::vector<Layer> after = m_layers;
    after.insert(after.begin() + index + 1, Layer{m_nextLayerId++, tr("%1 copy").arg(l.name), l.visible, false, std::make_shared<VoxelGrid>(*l.grid), layerMeshPath(index)});
    pushLayers(std::move(after), index + 1, tr("Duplicate Layer"));
}

void Document::renameLayer(int index, const QString &name)
{
    const QString n = name.trimmed();
    if (index < 0 || index >= layerCount() || n.isEmpty() || n == m_layers[std::size_t(index)].name)
        return;
    std::vector<Layer> after = m_layers;
    after[std::size_t(index)].name = n;
    pushLayers(std::move(after), m_current, tr("Rename Layer"));
}

void Document::moveLayer(int from, int to)
{
    to = std::clamp(to, 0, layerCount() - 1);
    if (from < 0 || from >= layerCount() || from == to)
        return;
    std::vector<Layer> after = m_layers;
    const Layer moved = after[std::size_t(from)];
    after.erase(after.begin() + from);
    after.insert(after.begin() + to, moved);
    int current = 0; // the current layer stays current where it goes
    for (int i = 0; i < int(after.size()); ++i)
        if (after[std::size_t(i)].id == currentLayerId())
            current = i;
    pushLayers(std::move(after), current, tr("Move Layer"));
}

void Document::setLayerVisible(int index, bool visible)
{
    if (index < 0 || index >= layerCount() || m_layers[std::size_t(index)].visible == visible)
        return;
    std::vector<Layer> after = m_layers;
    after[std::size_t(index)].visible = visible;
    pushLayers(std::move(after), m_current, visible ? tr("Show Layer") : tr("Hide Layer"));
}

void Document::setLayerLocked(int index, bool locked)
{
    if (index < 0 || index >= layerCount() || m_layers[std::size_t(index)].locked == locked)
        return;
    std::vector<Layer> after = m_layers;
    after[std::size_t(index)].locked = locked;
    pushLayers(std::move(after), m_current, locked ? tr("Lock Layer") : tr("Unlock Layer"));
}

GridSpec Document::grownToHold(const GridSpec &spec, const glm::dvec3 &min, const glm::dvec3 &max, glm::ivec3 &low, glm::ivec3 &high)
{
    const glm::dvec3 end = spec.origin + glm::dvec3(spec.dims) * spec.voxelSize;
    const glm::dvec3 before = glm::ceil((spec.origin - min) / spec.voxelSize), past = glm::ceil((max - end) / spec.voxelSize);
    for (int a = 0; a < 3; ++a) { // a voxel more where it grows: conservative voxels reach past the surface
        low[a] = before[a] > 0 ? int(std::min(before[a], double(GridSpec::MaxResolution))) + 1 : 0;
        high[a] = past[a] > 0 ? int(std::min(past[a], double(GridSpec::MaxResolution))) + 1 : 0;
    }
    GridSpec grown = spec;
    grown.dims = spec.dims + low + high;
    grown.origin = spec.origin - glm::dvec3(low) * spec.voxelSize;
    return grown;
}

Result<void> Document::fitsGrown(const VoxelGrid &grid, const glm::ivec3 &low, const glm::ivec3 &high) const
{
    if (!hasGrid())
        return makeError(Error::Kind::Input, tr("Open or voxelize a model first: a mesh added as a layer takes its voxel size."));
    const bool grows = low != glm::ivec3(0) || high != glm::ivec3(0);
    const glm::ivec3 dims = this->grid().spec().dims + low + high;
    if (glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution))))
        return makeError(Error::Kind::Input, tr("The mesh lies too far from the model: the grid would be %1 x %2 x %3 voxels, and a grid is at most %4 a side.")
                                                 .arg(dims.x).arg(dims.y).arg(dims.z).arg(GridSpec::MaxResolution));
    if (grid.spec().dims != dims)
        return makeError(Error::Kind::Input, tr("The new layer does not lie on the document's voxels."));
    if (grows)
        return editable(true);
    return {};
}

Result<void> Document::addGridAsLayer(VoxelGrid grid, const QString &name, const glm::ivec3 &low, const glm::ivec3 &high, const QString &meshPath)
{
    if (const Result<void> ok = fitsGrown(grid, low, high); !ok)
        return ok;
    m_undo.beginMacro(tr("Add Mesh as Layer"));
    if (low != glm::ivec3(0) || high != glm::ivec3(0))
        resizeCanvas(low, high); // (checked above: it cannot refuse)
    std::vector<Layer> after = m_layers;
    after.insert(after.begin() + m_current + 1, Layer{m_nextLayerId++, name.isEmpty() ? freeLayerName() : name, true, false,
                                                      std::make_shared<VoxelGrid>(std::move(grid)), meshPath});
    pushLayers(std::move(after), m_current + 1, tr("Add Mesh as Layer"));
    m_undo.endMacro();
    return {};
}

QString Document::layerMeshPath(int index) const
{
    if (index < 0 || index >= layerCount())
        return {};
    const Layer &l = m_layers[std::size_t(index)];
    return !l.meshPath.isEmpty() ? l.meshPath : l.id == 1 ? m_meshPath : QString();
}

Result<void> Document::canRevoxelizeLayer(int index) const
{
    if (index < 0 || index >= layerCount())
        return makeError(Error::Kind::Input, tr("There is no such layer."));
    const Layer &layer = m_layers[std::size_t(index)];
    if (!m_locked.isEmpty())
        return makeError(Error::Kind::Input, m_locked);
    if (layer.locked)
        return makeError(Error::Kind::Input, tr("The layer \u201c%1\u201d is locked: unlock it in the Layers panel first.").arg(layer.name));
    if (layerMeshPath(index).isEmpty())
        return makeError(Error::Kind::Input, tr("The layer \u201c%1\u201d was not made from a mesh: there is nothing to voxelize again.").arg(layer.name));
    return {};
}

Result<void> Document::revoxelizeLayer(int index, VoxelGrid grid, const glm::ivec3 &low, const glm::ivec3 &high)
{
    if (const Result<void> ok = canRevoxelizeLayer(index); !ok)
        return ok;
    if (const Result<void> ok = fitsGrown(grid, low, high); !ok)
        return ok;
    const int id = m_layers[std::size_t(index)].id;
    m_undo.beginMacro(tr("Voxelize Layer Again"));
    if (low != glm::ivec3(0) || high != glm::ivec3(0))
        resizeCanvas(low, high);
    std::vector<Layer> after = m_layers;
    for (Layer &l : after)
        if (l.id == id)
            l.grid = std::make_shared<VoxelGrid>(std::move(grid));
    pushLayers(std::move(after), m_current, tr("Voxelize Layer Again"));
    m_undo.endMacro();
    return {};
}

namespace {
/// @p below with @p above's voxels over it, the colour and normals of either.
VoxelGrid merged(const VoxelGrid &below, const VoxelGrid &above)
{
    VoxelGrid out = below;
    out.overlay(above);
    out.sortBlocks();
    return out;
}
} // namespace

Result<void> Document::mergeDown(int index)
{
    if (index <= 0 || index >= layerCount())
        return makeError(Error::Kind::Input, tr("The bottom layer has no layer below it to merge into."));
    const Layer &above = m_layers[std::size_t(index)], &below = m_layers[std::size_t(index - 1)];
    if (above.locked || below.locked)
        return makeError(Error::Kind::Input, tr("The layer \u201c%1\u201d is locked: unlock it to merge.").arg(above.locked ? above.name : below.name));
    std::vector<Layer> after = m_layers;
    Layer &into = after[std::size_t(index - 1)];
    into.id = m_nextLayerId++;
    into.grid = std::make_shared<VoxelGrid>(merged(*below.grid, *above.grid));
    into.visible = below.visible || above.visible;
    after.erase(after.begin() + index);
    pushLayers(std::move(after), index - 1, tr("Merge Down"));
    return {};
}

Result<void> Document::mergeVisible()
{
    std::vector<int> visible;
    for (int i = 0; i < layerCount(); ++i)
        if (m_layers[std::size_t(i)].visible)
            visible.push_back(i);
    if (visible.size() < 2)
        return makeError(Error::Kind::Input, tr("Merge Visible needs two visible layers or more."));
    for (int i : visible)
        if (m_layers[std::size_t(i)].locked)
            return makeError(Error::Kind::Input, tr("The layer \u201c%1\u201d is locked: unlock it to merge.").arg(m_layers[std::size_t(i)].name));
    VoxelGrid g = *m_layers[std::size_t(visible.front())].grid;
    for (std::size_t k = 1; k < visible.size(); ++k)
        g = merged(g, *m_layers[std::size_t(visible[k])].grid);
    std::vector<Layer> after;
    int current = 0;
    for (int i = 0; i < layerCount(); ++i) {
        if (i == visible.front()) {
            Layer into = m_layers[std::size_t(i)];
            into.id = m_nextLayerId++;
            into.grid = std::make_shared<VoxelGrid>(std::move(g));
            current = int(after.size());
            after.push_back(std::move(into));
        } else if (!m_layers[std::size_t(i)].visible) {
            after.push_back(m_layers[std::size_t(i)]);
        }
    }
    pushLayers(std::move(after), current, tr("Merge Visible"));
    return {};
}

} // namespace voxsmith
