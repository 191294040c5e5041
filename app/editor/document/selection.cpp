// The document's selection and what it can do: select, delete, fill, paint, hollow, move,
// turn, flip, copy and paste.
#include "document/commands.h"
#include "document/document.h"

#include <QtEndian>
#include <cstring>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <unordered_map>

namespace voxsmith {

namespace {

/// Cells past this many are refused by the operations that move, turn or paste voxels (their
/// undo steps keep the blocks they change, and the selection's new cells): a selection of a
/// solid's whole interior would take gigabytes.
constexpr std::uint64_t MaxEditedVoxels = std::uint64_t(1) << 26;

constexpr char CopyMagic[8] = {'V', 'X', 'S', 'M', 'C', 'O', 'P', '1'};

using Blocks = SwapBlocksCommand::Blocks;

/// A block being rebuilt: its voxels as dense arrays at VoxelBlock's offsets.
struct DenseBlock
{
    VoxelBlock::Mask mask{};
    std::array<VoxelAttributes, VoxelBlock::Size> attrs;

    explicit DenseBlock(const VoxelBlock *b)
    {
        if (!b)
            return;
        mask = b->mask();
        b->forEachOn([&](int o, const VoxelAttributes &a) { attrs[std::size_t(o)] = a; });
    }
    bool on(int o) const { return (mask[std::size_t(o >> 6)] >> (o & 63)) & 1u; }
    void set(int o, const VoxelAttributes &a)
    {
        mask[std::size_t(o >> 6)] |= std::uint64_t(1) << (o & 63);
        attrs[std::size_t(o)] = a;
    }
    void clear(int o) { mask[std::size_t(o >> 6)] &= ~(std::uint64_t(1) << (o & 63)); }
    /// Whether it holds what @p b holds (null: nothing).
    bool same(const VoxelBlock *b) const
    {
        if (!b)
            return VoxelBlock::countOf(mask) == 0;
        if (mask != b->mask())
            return false;
        bool equal = true;
        b->forEachOn([&](int o, const VoxelAttributes &a) { equal = equal && attrs[std::size_t(o)] == a; });
        return equal;
    }
    /// The block at @p origin holding these voxels; null when there are none.
    std::unique_ptr<VoxelBlock> block(const glm::ivec3 &origin) const
    {
        if (VoxelBlock::countOf(mask) == 0)
            return nullptr;
        auto out = std::make_unique<VoxelBlock>(origin);
        out->assign(mask, attrs.data());
        return out;
    }
};

/// Calls @p f(bit) for every bit of a VoxelMask block.
template<typename F>
void forEachBit(const VoxelMask::Bits &bits, const F &f)
{
    for (int w = 0; w < 8; ++w)
        for (std::uint64_t word = bits[std::size_t(w)]; word; word &= word - 1)
            f(64 * w + __builtin_ctzll(word));
}

/// The origins of the blocks that hold cells of @p a or @p b, each once.
std::vector<glm::ivec3> blocksOf(const VoxelMask &a, const VoxelMask &b)
{
    std::vector<glm::ivec3> out;
    a.forEachBlock([&](const glm::ivec3 &o, const VoxelMask::Bits &) { out.push_back(o); });
    b.forEachBlock([&](const glm::ivec3 &o, const VoxelMask::Bits &) { out.push_back(o); });
    auto less = [](const glm::ivec3 &p, const glm::ivec3 &q) { return std::tie(p.z, p.y, p.x) < std::tie(q.z, q.y, q.x); };
    std::sort(out.begin(), out.end(), less);
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

/// The blocks at @p origins rebuilt, in parallel: @p edit(origin, block) changes a copy of
/// the grid's block and returns how many voxels it changed (summed into @p changedVoxels);
/// only the blocks that differ come back.
template<typename Edit>
Blocks rebuildBlocks(const VoxelGrid &grid, const std::vector<glm::ivec3> &origins, const Edit &edit, std::size_t *changedVoxels = nullptr)
{
    std::vector<std::unique_ptr<VoxelBlock>> built(origins.size());
    std::vector<char> changed(origins.size(), 0);
    std::atomic<std::size_t> voxels{0};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, origins.size(), 32), [&](const tbb::blocked_range<std::size_t> &r) {
        std::size_t n = 0;
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const VoxelBlock *old = grid.findBlock(origins[i]);
            DenseBlock d(old);
            n += edit(origins[i], d);
            if (d.same(old))
                continue;
            changed[i] = 1;
            built[i] = d.block(origins[i]);
        }
        voxels += n;
    });
    if (changedVoxels)
        *changedVoxels = voxels;
    Blocks out;
    for (std::size_t i = 0; i < origins.size(); ++i)
        if (changed[i])
            out.emplace_back(origins[i], std::move(built[i]));
    return out;
}

std::uint32_t turnNormal(std::uint32_t code, int axis, bool flip)
{
    if (code == VoxelAttributes::NoNormal)
        return code;
    glm::vec3 n = decodeNormal(code);
    if (flip) {
        n[axis] = -n[axis];
    } else {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const float nu = n[u];
        n[u] = -n[v];
        n[v] = nu;
    }
    return encodeNormal(n);
}

} // namespace

bool Document::changeSelection(VoxelMask cells, SelectOp op, const QString &name)
{
    if (!hasGrid())
        return false;
    const glm::ivec3 dims = work().spec().dims;
    if (const auto b = cells.bounds(); b && (glm::any(glm::lessThan(b->first, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(b->second, dims)))) {
        VoxelMask inside;
        inside.insertBox(glm::max(b->first, glm::ivec3(0)), glm::min(b->second, dims - 1));
        cells.intersect(inside);
    }
    VoxelMask after = op == SelectOp::Replace ? std::move(cells) : m_cells;
    if (op == SelectOp::Add)
        after.unite(cells);
    else if (op == SelectOp::Subtract)
        after.subtract(cells);
    if (after == m_cells)
        return false;
    m_undo.push(new SetSelectionCommand(this, m_cells, std::move(after), name, nullptr, m_stroke));
    return true;
}

bool Document::selectAll()
{
    VoxelMask all;
    work().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { all.insert(p); });
    return changeSelection(std::move(all), SelectOp::Replace, tr("Select All"));
}

bool Document::selectNone() { return changeSelection(VoxelMask(), SelectOp::Replace, tr("Select None")); }

bool Document::invertSelection()
{
    if (!hasGrid())
        return false;
    return changeSelection(m_cells.inverted(work().spec().dims), SelectOp::Replace, tr("Invert Selection"));
}

VoxelMask Document::occupiedInBox(const glm::ivec3 &a, const glm::ivec3 &b) const
{
    VoxelMask out;
    const glm::ivec3 lo = glm::max(glm::min(a, b), glm::ivec3(0)), hi = glm::min(glm::max(a, b), work().spec().dims - 1);
    for (const auto &block : work().blocks()) {
        const glm::ivec3 o = block->origin();
        if (glm::any(glm::lessThan(o + 7, lo)) || glm::any(glm::greaterThan(o, hi)))
            continue;
        block->forEachOn([&](int offset, const VoxelAttributes &) {
            const glm::ivec3 p = o + VoxelBlock::localOf(offset);
            if (glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi)))
                out.insert(p);
        });
    }
    return out;
}

VoxelMask Document::connectedTo(const glm::ivec3 &seed, const edit::FloodOptions &options) const
{
    return edit::floodMask(work(), seed, options);
}

VoxelMask Document::withColour(Rgba8 colour, int tolerance) const
{
    VoxelMask out;
    const int t = tolerance < 0 ? 255 : tolerance;
    work().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const Rgba8 c = a.colour;
        if (std::abs(int(c.r) - int(colour.r)) <= t && std::abs(int(c.g) - int(colour.g)) <= t && std::abs(int(c.b) - int(colour.b)) <= t)
            out.insert(p);
    });
    return out;
}

std::size_t Document::deleteSelection(const QString &name)
{
    return edit(Mode::Erase, m_cells.cells(), {}, name.isEmpty() ? tr("Delete") : name, true);
}

Result<std::size_t> Document::fillSelection(Rgba8 colour)
{
    // Empty cells become voxels of the colour, and the voxels there take it (keeping their
    // normals): one step, block by block in parallel.
    if (const QString why = lockReason(); !why.isEmpty())
        return makeError(Error::Kind::Input, why);
    if (m_cells.count() > MaxEditedVoxels)
        return makeError(Error::Kind::Limit, tr("The selection is too big to fill (more than %1 cells).").arg(MaxEditedVoxels));
    if (m_cells.empty() || !hasGrid())
        return std::size_t(0);
    const bool hadColour = work().hasColour();
    std::size_t changed = 0;
    Blocks blocks = rebuildBlocks(work(), blocksOf(m_cells, VoxelMask()), [&](const glm::ivec3 &o, DenseBlock &d) -> std::size_t {
        std::size_t n = 0;
        if (const VoxelMask::Bits *cells = m_cells.findBlock(o))
            forEachBit(*cells, [&](int bit) {
                const int off = VoxelBlock::offsetOf(VoxelMask::cellOf(o, bit));
                if (!d.on(off)) {
                    d.set(off, VoxelAttributes{colour, VoxelAttributes::NoNormal, 0});
                    ++n;
                } else if (!(d.attrs[std::size_t(off)].colour == colour && hadColour)) {
                    d.attrs[std::size_t(off)].colour = colour;
                    ++n;
                }
            });
        return n;
    }, &changed);
    if (blocks.empty())
        return std::size_t(0);
    m_undo.push(new SwapBlocksCommand(this, std::move(blocks), tr("Fill Selection"), !hadColour));
    return changed;
}

std::size_t Document::replaceColour(Rgba8 from, int tolerance, Rgba8 to)
{
    return edit(Mode::Paint, withColour(from, tolerance).cells(), to, tr("Replace Colour"), true);
}

std::size_t Document::paintSelection(Rgba8 colour) { return edit(Mode::Paint, m_cells.cells(), colour, tr("Paint Selection"), true); }

std::size_t Document::hollowSelection()
{
    if (isLocked())
        return 0;
    std::vector<glm::ivec3> inner;
    VoxelGrid::Accessor acc = work().accessor();
    m_cells.forEach([&](const glm::ivec3 &p) {
        if (!acc.find(p))
            return;
        for (int axis = 0; axis < 3; ++axis)
            for (int s : {-1, 1}) {
                glm::ivec3 q = p;
                q[axis] += s;
                if (!work().spec().contains(q) || !acc.find(q))
                    return;
            }
        inner.push_back(p);
    });
    return edit(Mode::Erase, inner, {}, tr("Hollow"), true);
}

void Document::pushBlocksAndSelection(Blocks blocks, VoxelMask after, const QString &name, bool turnsColourOn)
{
    auto *step = new QUndoCommand(name);
    if (!blocks.empty())
        new SwapBlocksCommand(this, std::move(blocks), name, turnsColourOn, step);
    new SetSelectionCommand(this, m_cells, std::move(after), name, step);
    m_undo.push(step);
}

void Document::swapBlocks(int layer, Blocks &blocks)
{
    if (blocks.empty())
        return;
    glm::ivec3 lo(0x7fffffff), hi(-0x7fffffff);
    Layer &l = layerById(layer);
    for (auto &[origin, block] : blocks) {
        block = l.grid->exchangeBlock(origin, std::move(block));
        lo = glm::min(lo, origin);
        hi = glm::max(hi, origin + (VoxelBlock::Dim - 1));
    }
    layerChanged(l, lo, glm::min(hi, l.grid->spec().dims - 1));
}

template<typename Map>
Result<void> Document::remapSelection(const Map &map, const QString &name)
{
    // Each selected voxel's new place and attributes; the cells it leaves are cleared unless
    // another voxel lands there.
    const glm::ivec3 dims = work().spec().dims;
    VoxelMask after;
    bool inside = true;
    m_cells.forEach([&](const glm::ivec3 &p) {
        const glm::ivec3 q = map.cell(p);
        inside = inside && glm::all(glm::greaterThanEqual(q, glm::ivec3(0))) && glm::all(glm::lessThan(q, dims));
        after.insert(q);
    });
    if (!inside)
        return makeError(Error::Kind::Input, tr("The selection would leave the grid; nothing was changed."));
    if (m_cells.count() > MaxEditedVoxels)
        return makeError(Error::Kind::Limit, tr("The selection is too big to %1 (more than %2 cells).").arg(name.toLower()).arg(MaxEditedVoxels));
    // Block by block, in parallel: the selected voxels leave their cells, then each lands on
    // its new cell (the map is one to one; its source() finds where a cell's voxel comes
    // from), over what is there. Empty selected cells move no voxel and clear nothing.
    const VoxelGrid &grid = work();
    Blocks blocks = rebuildBlocks(grid, blocksOf(m_cells, after), [&](const glm::ivec3 &o, DenseBlock &d) -> std::size_t {
        if (const VoxelMask::Bits *left = m_cells.findBlock(o))
            forEachBit(*left, [&](int bit) { d.clear(VoxelBlock::offsetOf(VoxelMask::cellOf(o, bit))); });
        if (const VoxelMask::Bits *landed = after.findBlock(o)) {
            VoxelGrid::ConstAccessor reader = grid.constAccessor();
            forEachBit(*landed, [&](int bit) {
                const glm::ivec3 c = VoxelMask::cellOf(o, bit);
                if (const VoxelAttributes *a = reader.find(map.source(c))) {
                    VoxelAttributes b = *a;
                    b.normal = map.normal(a->normal);
                    d.set(VoxelBlock::offsetOf(c), b);
                }
            });
        }
        return 0;
    });
    pushBlocksAndSelection(std::move(blocks), std::move(after), name);
    return {};
}

Result<void> Document::moveSelection(const glm::ivec3 &offset)
{
    if (m_cells.empty() || offset == glm::ivec3(0))
        return {};
    if (const QString why = lockReason(); !why.isEmpty())
        return makeError(Error::Kind::Input, why);
    if (m_floating) {
        // The paste is made again further on, in place of the one before: one step, and
        // what the voxels covered comes back.
        const auto b = m_cells.bounds();
        if (glm::any(glm::lessThan(b->first + offset, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(b->second + offset, work().spec().dims)))
            return makeError(Error::Kind::Input, tr("The selection would leave the grid; nothing was changed."));
        const Floating f = *m_floating;
        m_floatingStep = true;
        m_undo.undo();
        const Result<std::size_t> r = paste(f.bytes, f.offset + offset);
        m_floatingStep = false;
        if (!r)
            return r.error();
        return {};
    }
    struct Shift
    {
        glm::ivec3 d;
        glm::ivec3 cell(const glm::ivec3 &p) const { return p + d; }
        glm::ivec3 source(const glm::ivec3 &q) const { return q - d; }
        std::uint32_t normal(std::uint32_t n) const { return n; }
    };
    return remapSelection(Shift{offset}, tr("Move"));
}

namespace {
/// A quarter turn about an axis within a box: the box turns about its centre (halves
/// rounded towards zero, so that four turns give the box back exactly).
struct BoxTurn
{
    int axis;
    glm::ivec3 lo, hi, newLo;
    /// A turn whose box starts at @p to (a whole grid's turn: 0).
    BoxTurn(int a, const glm::ivec3 &l, const glm::ivec3 &h, const glm::ivec3 &to) : axis(a), lo(l), hi(h), newLo(to) {}
    BoxTurn(int a, const glm::ivec3 &l, const glm::ivec3 &h) : axis(a), lo(l), hi(h), newLo(l)
    {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const int su = h[u] - l[u] + 1, sv = h[v] - l[v] + 1;
        newLo[u] = l[u] + (su - sv) / 2;
        newLo[v] = l[v] + (sv - su) / 2;
    }
    glm::ivec3 cell(const glm::ivec3 &p) const
    {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        glm::ivec3 q = p;
        q[u] = newLo[u] + (hi[v] - p[v]);
        q[v] = newLo[v] + (p[u] - lo[u]);
        return q;
    }
    /// The cell that lands on @p q.
    glm::ivec3 source(const glm::ivec3 &q) const
    {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        glm::ivec3 p = q;
        p[v] = hi[v] - (q[u] - newLo[u]);
        p[u] = lo[u] + (q[v] - newLo[v]);
        return p;
    }
    std::uint32_t normal(std::uint32_t n) const { return turnNormal(n, axis, false); }
};

/// A mirror along an axis within a box.
struct BoxFlip
{
    int axis;
    glm::ivec3 lo, hi;
    glm::ivec3 cell(glm::ivec3 p) const
    {
        p[axis] = lo[axis] + hi[axis] - p[axis];
        return p;
    }
    glm::ivec3 source(const glm::ivec3 &q) const { return cell(q); }
    std::uint32_t normal(std::uint32_t n) const { return turnNormal(n, axis, true); }
};

/// The whole grid under @p map, in a grid of @p dims (the other spec as @p grid's).
template<typename Map>
VoxelGrid remapGrid(const VoxelGrid &grid, const glm::ivec3 &dims, const Map &map)
{
    GridSpec spec = grid.spec();
    spec.dims = dims;
    VoxelGrid out = grid.emptyLike(spec);
    VoxelGrid::Accessor acc = out.accessor();
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        VoxelAttributes b = a;
        b.normal = map.normal(a.normal);
        acc.setVoxel(map.cell(p), b);
    });
    out.sortBlocks();
    return out;
}
} // namespace

Result<void> Document::turn(int axis, int quarterTurns)
{
    if (!hasGrid() || axis < 0 || axis > 2)
        return {};
    const int q = ((quarterTurns % 4) + 4) % 4;
    if (q == 0)
        return {};
    if (const Result<void> ok = editable(m_cells.empty()); !ok)
        return ok;
    const QString name = tr("Turn");
    if (m_cells.empty()) {
        pushWholeModel([&](const VoxelGrid &layer) {
            VoxelGrid g = layer;
            for (int i = 0; i < q; ++i) {
                const glm::ivec3 dims = g.spec().dims;
                glm::ivec3 turned = dims;
                const int u = (axis + 1) % 3, v = (axis + 2) % 3;
                turned[u] = dims[v];
                turned[v] = dims[u];
                g = remapGrid(g, turned, BoxTurn(axis, glm::ivec3(0), dims - 1, glm::ivec3(0)));
            }
            return g;
        }, name);
        return {};
    }
    // The selection's box turns about its centre, a quarter turn at a time, as one step. The
    // box is either as it was or as after the first quarter turn, so the first decides whether
    // the turns stay in the grid.
    const auto b = m_cells.bounds();
    if (q == 2) { // a half turn keeps the box where it is, whatever fits a quarter turn
        struct HalfTurn
        {
            BoxFlip u, v;
            glm::ivec3 cell(const glm::ivec3 &p) const { return v.cell(u.cell(p)); }
            glm::ivec3 source(const glm::ivec3 &q) const { return u.cell(v.cell(q)); }
            std::uint32_t normal(std::uint32_t n) const { return v.normal(u.normal(n)); }
        };
        return remapSelection(HalfTurn{{(axis + 1) % 3, b->first, b->second}, {(axis + 2) % 3, b->first, b->second}}, name);
    }
    const BoxTurn first(axis, b->first, b->second);
    const glm::ivec3 lo = first.cell(glm::ivec3(b->first.x, b->second.y, b->second.z)), hi = first.cell(glm::ivec3(b->second.x, b->first.y, b->first.z));
    const glm::ivec3 turnedLo = glm::min(lo, hi), turnedHi = glm::max(lo, hi);
    if (glm::any(glm::lessThan(turnedLo, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(turnedHi, work().spec().dims)))
        return makeError(Error::Kind::Input, tr("The selection would leave the grid; nothing was changed."));
    if (q == 1 || m_cells.count() > MaxEditedVoxels)
        return remapSelection(first, name); // (which refuses too big a selection)
    m_undo.beginMacro(name); // nothing below refuses: the first turn decided
    Result<void> r;
    for (int i = 0; i < q && r; ++i)
        r = remapSelection(BoxTurn(axis, m_cells.bounds()->first, m_cells.bounds()->second), name);
    m_undo.endMacro();
    return r;
}

Result<void> Document::flip(int axis)
{
    if (!hasGrid() || axis < 0 || axis > 2)
        return {};
    if (const Result<void> ok = editable(m_cells.empty()); !ok)
        return ok;
    if (m_cells.empty()) {
        pushWholeModel([axis](const VoxelGrid &layer) { return remapGrid(layer, layer.spec().dims, BoxFlip{axis, glm::ivec3(0), layer.spec().dims - 1}); },
                       tr("Flip"));
        return {};
    }
    const auto b = m_cells.bounds();
    return remapSelection(BoxFlip{axis, b->first, b->second}, tr("Flip"));
}

Result<void> Document::resizeCanvas(const glm::ivec3 &low, const glm::ivec3 &high, const QString &name)
{
    if (!hasGrid())
        return makeError(Error::Kind::Input, tr("There is no grid to resize."));
    const GridSpec &spec = grid().spec();
    const glm::ivec3 dims = spec.dims + low + high;
    if (glm::any(glm::lessThan(dims, glm::ivec3(1))) || glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution))))
        return makeError(Error::Kind::Input, tr("A grid is 1 to %1 voxels along each side; this one would be %2 x %3 x %4.")
                                                 .arg(GridSpec::MaxResolution).arg(dims.x).arg(dims.y).arg(dims.z));
    if (low == glm::ivec3(0) && high == glm::ivec3(0))
        return {};
    if (const Result<void> ok = editable(true); !ok)
        return ok;
    GridSpec resized = spec;
    resized.dims = dims;
    resized.origin = spec.origin - glm::dvec3(low) * spec.voxelSize;
    pushWholeModel([&](const VoxelGrid &layer) {
        VoxelGrid g = layer.emptyLike(resized);
        VoxelGrid::Accessor acc = g.accessor();
        layer.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
            const glm::ivec3 q = p + low;
            if (resized.contains(q))
                acc.setVoxel(q, a);
        });
        g.sortBlocks();
        return g;
    }, name.isEmpty() ? tr("Resize Canvas") : name);
    return {};
}

Result<void> Document::cropToSelection()
{
    const auto b = m_cells.bounds();
    if (!b)
        return makeError(Error::Kind::Input, tr("Select what to keep first: Crop shrinks the grid to the selection's box."));
    return resizeCanvas(-b->first, -(work().spec().dims - 1 - b->second), tr("Crop"));
}

namespace {
// The clipboard's bytes: the magic, a colour flag (1 byte), the voxel count (8 bytes), then
// per voxel x, y, z (signed) and the packed colour, normal and samples, each 4 bytes, all
// little-endian.
constexpr std::size_t CopyHeader = sizeof CopyMagic + 1 + 8, CopyRecord = 24;
} // namespace

QByteArray Document::copySelection() const
{
    if (m_cells.empty())
        return {};
    std::vector<std::pair<glm::ivec3, VoxelAttributes>> voxels;
    VoxelGrid::ConstAccessor reader = work().constAccessor();
    m_cells.forEach([&](const glm::ivec3 &p) {
        if (const VoxelAttributes *a = reader.find(p))
            voxels.emplace_back(p, *a);
    });
    QByteArray out(qsizetype(CopyHeader + CopyRecord * voxels.size()), Qt::Uninitialized);
    uchar *d = reinterpret_cast<uchar *>(out.data());
    std::memcpy(d, CopyMagic, sizeof CopyMagic);
    d[sizeof CopyMagic] = work().hasColour() ? 1 : 0;
    qToLittleEndian<quint64>(voxels.size(), d + sizeof CopyMagic + 1);
    d += CopyHeader;
    for (const auto &[p, a] : voxels) {
        const quint32 record[6] = {quint32(p.x), quint32(p.y), quint32(p.z), packRgba8(a.colour), a.normal, a.samples};
        qToLittleEndian<quint32>(record, 6, d);
        d += CopyRecord;
    }
    return out;
}

bool Document::dropFloating()
{
    if (!m_floating)
        return false;
    m_floating.reset(); // (before the undo, whose change signals the views see)
    m_floatingStep = true;
    m_undo.undo();
    m_floatingStep = false;
    return true;
}

Result<std::size_t> Document::paste(const QByteArray &bytes, const glm::ivec3 &offset)
{
    if (const QString why = lockReason(); !why.isEmpty())
        return makeError(Error::Kind::Input, why);
    const Error bad = makeError(Error::Kind::Input, tr("The clipboard holds no voxels copied from Voxsmith."));
    if (!hasGrid() || std::size_t(bytes.size()) < CopyHeader || std::memcmp(bytes.constData(), CopyMagic, sizeof CopyMagic) != 0)
        return bad;
    const uchar *d = reinterpret_cast<const uchar *>(bytes.constData());
    const bool colour = d[sizeof CopyMagic] != 0;
    const quint64 n = qFromLittleEndian<quint64>(d + sizeof CopyMagic + 1);
    if (n > MaxEditedVoxels || std::size_t(bytes.size()) != CopyHeader + CopyRecord * n)
        return bad;
    d += CopyHeader;
    std::vector<std::pair<glm::ivec3, VoxelAttributes>> voxels(static_cast<std::size_t>(n));
    glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    for (auto &[p, a] : voxels) {
        quint32 record[6];
        qFromLittleEndian<quint32>(d, 6, record);
        d += CopyRecord;
        p = glm::ivec3(qint32(record[0]), qint32(record[1]), qint32(record[2])) + offset;
        a = VoxelAttributes{unpackRgba8(record[3]), record[4], record[5]};
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    if (voxels.empty())
        return std::size_t(0);
    const glm::ivec3 dims = work().spec().dims;
    const glm::i64vec3 size = glm::i64vec3(hi) - glm::i64vec3(lo) + std::int64_t(1); // (crafted bytes may span every int)
    if (glm::any(glm::greaterThan(size, glm::i64vec3(dims))))
        return makeError(Error::Kind::Input, tr("The copied voxels (%1 x %2 x %3) do not fit in this grid (%4 x %5 x %6).")
                                                 .arg(size.x).arg(size.y).arg(size.z).arg(dims.x).arg(dims.y).arg(dims.z));
    // Where they were, moved in just enough to be inside.
    const glm::ivec3 shift = glm::max(glm::ivec3(0) - lo, glm::ivec3(0)) + glm::min(dims - 1 - hi, glm::ivec3(0));
    // Sorted into the blocks they land in, then each block rebuilt (in parallel) with its
    // voxels over what is there; where a cell comes twice the first copy wins.
    VoxelMask after;
    std::vector<std::vector<std::uint32_t>> byBlock;
    std::unordered_map<std::uint64_t, std::uint32_t> slot;
    std::uint64_t lastKey = ~std::uint64_t(0);
    std::uint32_t last = 0;
    for (std::uint32_t i = 0; i < voxels.size(); ++i) {
        const glm::ivec3 q = voxels[i].first + shift;
        const glm::ivec3 o = VoxelBlock::originOf(q);
        const std::uint64_t k = edit::key(o);
        if (k != lastKey) {
            const auto [it, fresh] = slot.try_emplace(k, std::uint32_t(byBlock.size()));
            if (fresh)
                byBlock.emplace_back();
            lastKey = k;
            last = it->second;
        }
        byBlock[last].push_back(i);
        after.insert(q);
    }
    std::size_t changed = 0;
    Blocks blocks = rebuildBlocks(work(), blocksOf(after, VoxelMask()), [&](const glm::ivec3 &o, DenseBlock &d) -> std::size_t {
        std::size_t n = 0;
        const std::vector<std::uint32_t> &mine = byBlock[slot.at(edit::key(o))];
        for (auto it = mine.rbegin(); it != mine.rend(); ++it) { // backwards: the first copy wins
            const auto &[p, a] = voxels[*it];
            const int off = VoxelBlock::offsetOf(p + shift);
            n += !d.on(off) || !(d.attrs[std::size_t(off)] == a);
            d.set(off, a);
        }
        return n;
    }, &changed);
    const bool floatingStep = std::exchange(m_floatingStep, true);
    m_floating = Floating{bytes, offset + shift}; // before the step, which the views see
    pushBlocksAndSelection(std::move(blocks), std::move(after), tr("Paste"), colour && !work().hasColour());
    m_floatingStep = floatingStep;
    return changed;
}

void Document::applySelection(const VoxelMask &cells)
{
    m_cells = cells;
    const auto b = m_cells.bounds();
    Q_EMIT changed(Change::Selection, b ? b->first : glm::ivec3(0), b ? b->second : glm::ivec3(0));
}

void Document::swapGrids(std::vector<std::pair<int, VoxelGrid>> &others)
{
    for (auto &[id, g] : others)
        std::swap(*layerById(id).grid, g);
    m_cells.clear();
    m_selection.reset();
    m_hovered.reset();
    refreshShown(std::nullopt);
    m_cursor = glm::clamp(m_cursor, glm::ivec3(0), glm::max(grid().spec().dims - 1, glm::ivec3(0)));
    Q_EMIT changed(Change::Grid, {}, {});
}

} // namespace voxsmith
