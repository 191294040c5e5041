// The document's selection and what it can do: select, delete, fill, paint, hollow, move,
// turn, flip, copy and paste.
#include "document/commands.h"
#include "document/document.h"

#include <QDataStream>
#include <cstring>
#include <QIODevice>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <unordered_map>

namespace voxsmith {

namespace {

/// Cells past this many are refused by the operations that keep each voxel's before and
/// after (44 bytes each): a selection of a solid's whole interior would take gigabytes.
constexpr std::uint64_t MaxEditedVoxels = std::uint64_t(1) << 26;

constexpr char CopyMagic[8] = {'V', 'X', 'S', 'M', 'C', 'O', 'P', '1'};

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
    const glm::ivec3 dims = m_grid.spec().dims;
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
    m_undo.push(new SetSelectionCommand(this, m_cells, std::move(after), name));
    return true;
}

bool Document::selectAll()
{
    VoxelMask all;
    m_grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { all.insert(p); });
    return changeSelection(std::move(all), SelectOp::Replace, tr("Select All"));
}

bool Document::selectNone() { return changeSelection(VoxelMask(), SelectOp::Replace, tr("Select None")); }

bool Document::invertSelection()
{
    if (!hasGrid())
        return false;
    return changeSelection(m_cells.inverted(m_grid.spec().dims), SelectOp::Replace, tr("Invert Selection"));
}

VoxelMask Document::occupiedInBox(const glm::ivec3 &a, const glm::ivec3 &b) const
{
    VoxelMask out;
    const glm::ivec3 lo = glm::max(glm::min(a, b), glm::ivec3(0)), hi = glm::min(glm::max(a, b), m_grid.spec().dims - 1);
    for (const auto &block : m_grid.blocks()) {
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
    VoxelMask out;
    for (const glm::ivec3 &p : edit::floodFill(m_grid, seed, options))
        out.insert(p);
    return out;
}

VoxelMask Document::withColour(Rgba8 colour, int tolerance) const
{
    VoxelMask out;
    const int t = tolerance < 0 ? 255 : tolerance;
    m_grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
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

std::size_t Document::fillSelection(Rgba8 colour)
{
    // Empty cells become voxels of the colour, and the voxels there take it: one step.
    const std::vector<glm::ivec3> cells = m_cells.cells();
    if (cells.size() > MaxEditedVoxels)
        return 0;
    std::vector<VoxelChange> changes;
    VoxelGrid::Accessor acc = m_grid.accessor();
    for (const glm::ivec3 &p : cells) {
        const VoxelAttributes *a = acc.find(p);
        if (!a)
            changes.push_back({p, std::nullopt, VoxelAttributes{colour, VoxelAttributes::NoNormal, 0}});
        else if (!(a->colour == colour && m_grid.hasColour()))
            changes.push_back({p, *a, VoxelAttributes{colour, a->normal, a->samples}});
    }
    if (changes.empty())
        return 0;
    const std::size_t n = changes.size();
    m_undo.push(new SetVoxelsCommand(this, std::move(changes), tr("Fill Selection"), 0, !m_grid.hasColour()));
    return n;
}

std::size_t Document::replaceColour(Rgba8 from, int tolerance, Rgba8 to)
{
    return edit(Mode::Paint, withColour(from, tolerance).cells(), to, tr("Replace Colour"), true);
}

std::size_t Document::paintSelection(Rgba8 colour) { return edit(Mode::Paint, m_cells.cells(), colour, tr("Paint Selection"), true); }

std::size_t Document::hollowSelection()
{
    std::vector<glm::ivec3> inner;
    VoxelGrid::Accessor acc = m_grid.accessor();
    m_cells.forEach([&](const glm::ivec3 &p) {
        if (!acc.find(p))
            return;
        for (int axis = 0; axis < 3; ++axis)
            for (int s : {-1, 1}) {
                glm::ivec3 q = p;
                q[axis] += s;
                if (!m_grid.spec().contains(q) || !acc.find(q))
                    return;
            }
        inner.push_back(p);
    });
    return edit(Mode::Erase, inner, {}, tr("Hollow"), true);
}

void Document::pushVoxelsAndSelection(std::vector<VoxelChange> changes, VoxelMask after, const QString &name)
{
    auto *step = new QUndoCommand(name);
    if (!changes.empty())
        new SetVoxelsCommand(this, std::move(changes), name, 0, false, step);
    new SetSelectionCommand(this, m_cells, std::move(after), name, step);
    m_undo.push(step);
}

template<typename Map>
Result<void> Document::remapSelection(const Map &map, const QString &name)
{
    // Each selected voxel's new place and attributes; the cells it leaves are cleared unless
    // another voxel lands there.
    const glm::ivec3 dims = m_grid.spec().dims;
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
    // The map is one to one: each selected voxel lands on its new cell (over what is there,
    // whose state before is the grid's now), and each cell it left that no voxel lands on is
    // cleared. Empty selected cells move no voxel and clear nothing.
    VoxelGrid::Accessor acc = m_grid.accessor();
    VoxelMask landed;
    m_cells.forEach([&](const glm::ivec3 &p) {
        if (acc.find(p))
            landed.insert(map.cell(p));
    });
    std::vector<VoxelChange> changes;
    changes.reserve(std::size_t(2 * landed.count()));
    m_cells.forEach([&](const glm::ivec3 &p) {
        const VoxelAttributes *a = acc.find(p);
        if (!a)
            return;
        if (!landed.contains(p))
            changes.push_back({p, *a, std::nullopt});
        VoxelAttributes b = *a;
        b.normal = map.normal(a->normal);
        const glm::ivec3 q = map.cell(p);
        const VoxelAttributes *there = acc.find(q);
        changes.push_back({q, there ? std::optional<VoxelAttributes>(*there) : std::nullopt, b});
    });
    std::erase_if(changes, [](const VoxelChange &c) { return c.before == c.after; });
    pushVoxelsAndSelection(std::move(changes), std::move(after), name);
    return {};
}

Result<void> Document::moveSelection(const glm::ivec3 &offset)
{
    if (m_cells.empty() || offset == glm::ivec3(0))
        return {};
    struct Shift
    {
        glm::ivec3 d;
        glm::ivec3 cell(const glm::ivec3 &p) const { return p + d; }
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
    std::uint32_t normal(std::uint32_t n) const { return turnNormal(n, axis, true); }
};

/// The whole grid under @p map, in a grid of @p dims (the other spec as @p grid's).
template<typename Map>
VoxelGrid remapGrid(const VoxelGrid &grid, const glm::ivec3 &dims, const Map &map)
{
    GridSpec spec = grid.spec();
    spec.dims = dims;
    VoxelGrid out(spec);
    out.setHasColour(grid.hasColour());
    out.setHasNormals(grid.hasNormals());
    out.metadata() = grid.metadata();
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
    const QString name = tr("Turn");
    if (m_cells.empty()) {
        VoxelGrid g = m_grid;
        for (int i = 0; i < q; ++i) {
            const glm::ivec3 dims = g.spec().dims;
            glm::ivec3 turned = dims;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            turned[u] = dims[v];
            turned[v] = dims[u];
            g = remapGrid(g, turned, BoxTurn(axis, glm::ivec3(0), dims - 1, glm::ivec3(0)));
        }
        m_undo.push(new SwapGridCommand(this, std::move(g), name));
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
            std::uint32_t normal(std::uint32_t n) const { return v.normal(u.normal(n)); }
        };
        return remapSelection(HalfTurn{{(axis + 1) % 3, b->first, b->second}, {(axis + 2) % 3, b->first, b->second}}, name);
    }
    const BoxTurn first(axis, b->first, b->second);
    const glm::ivec3 lo = first.cell(glm::ivec3(b->first.x, b->second.y, b->second.z)), hi = first.cell(glm::ivec3(b->second.x, b->first.y, b->first.z));
    const glm::ivec3 turnedLo = glm::min(lo, hi), turnedHi = glm::max(lo, hi);
    if (glm::any(glm::lessThan(turnedLo, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(turnedHi, m_grid.spec().dims)))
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
    if (m_cells.empty()) {
        m_undo.push(new SwapGridCommand(this, remapGrid(m_grid, m_grid.spec().dims, BoxFlip{axis, glm::ivec3(0), m_grid.spec().dims - 1}), tr("Flip")));
        return {};
    }
    const auto b = m_cells.bounds();
    return remapSelection(BoxFlip{axis, b->first, b->second}, tr("Flip"));
}

Result<void> Document::resizeCanvas(const glm::ivec3 &low, const glm::ivec3 &high, const QString &name)
{
    if (!hasGrid())
        return makeError(Error::Kind::Input, tr("There is no grid to resize."));
    const GridSpec &spec = m_grid.spec();
    const glm::ivec3 dims = spec.dims + low + high;
    if (glm::any(glm::lessThan(dims, glm::ivec3(1))) || glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution))))
        return makeError(Error::Kind::Input, tr("A grid is 1 to %1 voxels along each side; this one would be %2 x %3 x %4.")
                                                 .arg(GridSpec::MaxResolution).arg(dims.x).arg(dims.y).arg(dims.z));
    if (low == glm::ivec3(0) && high == glm::ivec3(0))
        return {};
    GridSpec resized = spec;
    resized.dims = dims;
    resized.origin = spec.origin - glm::dvec3(low) * spec.voxelSize;
    VoxelGrid g(resized);
    g.setHasColour(m_grid.hasColour());
    g.setHasNormals(m_grid.hasNormals());
    g.metadata() = m_grid.metadata();
    VoxelGrid::Accessor acc = g.accessor();
    m_grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const glm::ivec3 q = p + low;
        if (resized.contains(q))
            acc.setVoxel(q, a);
    });
    g.sortBlocks();
    m_undo.push(new SwapGridCommand(this, std::move(g), name.isEmpty() ? tr("Resize Canvas") : name));
    return {};
}

Result<void> Document::cropToSelection()
{
    const auto b = m_cells.bounds();
    if (!b)
        return makeError(Error::Kind::Input, tr("Select what to keep first: Crop shrinks the grid to the selection's box."));
    return resizeCanvas(-b->first, -(m_grid.spec().dims - 1 - b->second), tr("Crop"));
}

QByteArray Document::copySelection() const
{
    if (m_cells.empty())
        return {};
    QByteArray out;
    QDataStream s(&out, QIODevice::WriteOnly);
    s.setByteOrder(QDataStream::LittleEndian);
    s.writeRawData(CopyMagic, sizeof CopyMagic);
    std::vector<std::pair<glm::ivec3, VoxelAttributes>> voxels;
    VoxelGrid::Accessor acc = const_cast<VoxelGrid &>(m_grid).accessor();
    m_cells.forEach([&](const glm::ivec3 &p) {
        if (const VoxelAttributes *a = acc.find(p))
            voxels.emplace_back(p, *a);
    });
    s << quint8(m_grid.hasColour()) << quint64(voxels.size());
    for (const auto &[p, a] : voxels)
        s << qint32(p.x) << qint32(p.y) << qint32(p.z) << quint32(packRgba8(a.colour)) << quint32(a.normal) << quint32(a.samples);
    return out;
}

Result<std::size_t> Document::paste(const QByteArray &bytes)
{
    const Error bad = makeError(Error::Kind::Input, tr("The clipboard holds no voxels copied from Voxsmith."));
    if (!hasGrid())
        return bad;
    QDataStream s(bytes);
    s.setByteOrder(QDataStream::LittleEndian);
    char magic[sizeof CopyMagic];
    quint8 colour = 0;
    quint64 n = 0;
    if (s.readRawData(magic, sizeof magic) != int(sizeof magic) || std::memcmp(magic, CopyMagic, sizeof magic) != 0)
        return bad;
    s >> colour >> n;
    constexpr std::uint64_t Record = 24;
    if (s.status() != QDataStream::Ok || n > std::uint64_t(bytes.size()) / Record || n > MaxEditedVoxels)
        return bad;
    std::vector<std::pair<glm::ivec3, VoxelAttributes>> voxels(static_cast<std::size_t>(n));
    glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    for (auto &[p, a] : voxels) {
        qint32 x, y, z;
        quint32 c, normal, samples;
        s >> x >> y >> z >> c >> normal >> samples;
        p = {x, y, z};
        a = VoxelAttributes{unpackRgba8(c), normal, samples};
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    if (s.status() != QDataStream::Ok || !s.atEnd())
        return bad;
    if (voxels.empty())
        return std::size_t(0);
    const glm::ivec3 dims = m_grid.spec().dims;
    if (glm::any(glm::greaterThan(hi - lo + 1, dims)))
        return makeError(Error::Kind::Input, tr("The copied voxels (%1 x %2 x %3) do not fit in this grid (%4 x %5 x %6).")
                                                 .arg(hi.x - lo.x + 1).arg(hi.y - lo.y + 1).arg(hi.z - lo.z + 1).arg(dims.x).arg(dims.y).arg(dims.z));
    // Where they were, moved in just enough to be inside.
    const glm::ivec3 shift = glm::max(glm::ivec3(0) - lo, glm::ivec3(0)) + glm::min(dims - 1 - hi, glm::ivec3(0));
    std::vector<VoxelChange> changes;
    VoxelMask after;
    VoxelGrid::Accessor acc = m_grid.accessor();
    for (const auto &[p, a] : voxels) {
        const glm::ivec3 q = p + shift;
        if (after.contains(q))
            continue;
        after.insert(q);
        const VoxelAttributes *now = acc.find(q);
        if (!now || !(*now == a))
            changes.push_back({q, now ? std::optional<VoxelAttributes>(*now) : std::nullopt, a});
    }
    const std::size_t changed = changes.size();
    const bool turnsColourOn = colour && !m_grid.hasColour();
    auto *step = new QUndoCommand(tr("Paste"));
    if (!changes.empty())
        new SetVoxelsCommand(this, std::move(changes), tr("Paste"), 0, turnsColourOn, step);
    new SetSelectionCommand(this, m_cells, std::move(after), tr("Paste"), step);
    m_undo.push(step);
    return changed;
}

void Document::applySelection(const VoxelMask &cells)
{
    m_cells = cells;
    const auto b = m_cells.bounds();
    Q_EMIT changed(Change::Selection, b ? b->first : glm::ivec3(0), b ? b->second : glm::ivec3(0));
}

void Document::swapGrid(VoxelGrid &other)
{
    std::swap(m_grid, other);
    m_cells.clear();
    m_selection.reset();
    m_hovered.reset();
    m_cursor = glm::clamp(m_cursor, glm::ivec3(0), glm::max(m_grid.spec().dims - 1, glm::ivec3(0)));
    Q_EMIT changed(Change::Grid, {}, {});
}

} // namespace voxsmith
