// The .vdb writer: OpenVDB's file layout (format 224, as OpenVDB 10 writes it), produced
// straight from the VoxelGrid's blocks with Blosc, without OpenVDB. Reading is OpenVDB's job
// (openvdbreader.cpp), installed by the programs that read.
#include "formats/vdbformat.h"
#include "formats/vdbhelper.h"

#include "grid/colour.h"
#include "mesh/trianglemesh.h"
#include "moduleloader.h"

#include <QFileDevice>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QSet>
#include <QSaveFile>

#include <blosc.h>
#include <unistd.h>

#include <glm/common.hpp>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace voxsmith {

namespace {

std::mutex g_openVdbMutex;
VdbFormat::OpenVdb g_openVdb;
bool g_moduleTried = false;
Error g_moduleError{Error::Kind::Unsupported, QStringLiteral("OpenVDB is not in this program")};

// io::Archive and friends, OpenVDB 10.
constexpr std::int64_t Magic = 0x56444220;
constexpr std::uint32_t FileVersion = 224, LibraryMajor = 10, LibraryMinor = 0;
constexpr std::uint32_t CompressActiveMask = 0x2, CompressBlosc = 0x4;
constexpr std::int8_t NoMaskOrInactiveValues = 0; // every inactive value is the background
constexpr int Log2Leaf = 3, Log2Node4 = 4, Log2Node5 = 5;
constexpr int Node4Total = Log2Leaf + Log2Node4, Node5Total = Node4Total + Log2Node5; // 7, 12



void putString(std::string &out, std::string_view s)
{
    put(out, std::uint32_t(s.size()));
    out.append(s);
}

/// io::bloscToStream(): an int64 byte count, then the LZ4 Blosc frame (level 9, shuffle,
/// 4-byte items, one block); a negative count and the raw bytes where Blosc cannot compress.
void putBloscBlock(std::string &out, const void *data, std::size_t bytes)
{
    thread_local std::vector<char> frame;
    frame.resize(bytes + BLOSC_MAX_OVERHEAD);
    const int n = blosc_compress_ctx(9, 1, sizeof(float), bytes, data, frame.data(), frame.size(), BLOSC_LZ4_COMPNAME, bytes, 1);
    if (n <= 0) {
        put(out, -std::int64_t(bytes));
        out.append(static_cast<const char *>(data), bytes);
    } else {
        put(out, std::int64_t(n));
        out.append(frame.data(), std::size_t(n));
    }
}

/// compression::bloscCompress() (used for metadata arrays): nothing under 49 bytes, input
/// zero-padded to 128 bytes, and nothing unless the frame is smaller than the input.
bool bloscArray(const void *data, std::size_t bytes, std::string &frame)
{
    constexpr std::size_t Minimum = 48, Pad = 128;
    if (bytes <= Minimum || bytes + Pad + BLOSC_MAX_OVERHEAD > std::size_t(BLOSC_MAX_BUFFERSIZE))
        return false;
    std::string padded;
    const void *input = data;
    std::size_t inputBytes = bytes;
    if (bytes < Pad) {
        padded.assign(Pad, '\0');
        std::memcpy(padded.data(), data, bytes);
        input = padded.data();
        inputBytes = Pad;
    }
    frame.resize(bytes + (bytes < Pad ? Pad : 0) + BLOSC_MAX_OVERHEAD);
    const int n = blosc_compress_ctx(9, 1, sizeof(float), inputBytes, input, frame.data(), frame.size(), BLOSC_LZ4_COMPNAME, inputBytes, 1);
    if (n <= 0 || std::size_t(n) >= bytes)
        return false;
    frame.resize(std::size_t(n));
    return true;
}

/// A MetaMap: entries sorted by name, each name, type name, byte count and value.
class MetaMap
{
public:
    void string(const std::string &name, std::string_view value) { m_entries[name] = {"string", std::string(value)}; }
    void vec3i(const std::string &name, const glm::ivec3 &v)
    {
        std::string bytes;
        put(bytes, std::int32_t(v.x)), put(bytes, std::int32_t(v.y)), put(bytes, std::int32_t(v.z));
        m_entries[name] = {"vec3i", bytes};
    }
    void int64(const std::string &name, std::int64_t v)
    {
        std::string bytes;
        put(bytes, v);
        m_entries[name] = {"int64", bytes};
    }
    void raw(const std::string &name, const char *type, std::string bytes) { m_entries[name] = {type, std::move(bytes)}; }

    void writeTo(std::string &out) const
    {
        put(out, std::uint32_t(m_entries.size()));
        for (const auto &[name, entry] : m_entries) {
            putString(out, name);
            putString(out, entry.first);
            putString(out, entry.second); // the value's size, then the value
        }
    }

private:
    std::map<std::string, std::pair<std::string, std::string>> m_entries;
};

/// Transform::write() of a UniformScaleTranslateMap (scale s, then translation t), with the
/// derived values OpenVDB stores alongside.
void putTransform(std::string &out, double s, const glm::dvec3 &t)
{
    putString(out, "UniformScaleTranslateMap");
    auto vec = [&](double x, double y, double z) { put(out, x), put(out, y), put(out, z); };
    const double inverse = 1.0 / s;
    vec(t.x, t.y, t.z);
    vec(s, s, s);
    vec(std::abs(s), std::abs(s), std::abs(s));
    vec(inverse, inverse, inverse);
    vec(inverse * inverse, inverse * inverse, inverse * inverse);
    vec(inverse / 2, inverse / 2, inverse / 2);
}

/// A block and its 26 neighbours (null where the grid has none), at
/// (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1): the block itself at 13.
using Neighbours = std::array<const VoxelBlock *, 27>;

constexpr glm::ivec3 neighbourOffset(int k) { return {k / 9 - 1, (k / 3) % 3 - 1, k % 3 - 1}; }

/// For each neighbour k of a block (neighbourOffset()), the voxels of the neighbour beside
/// the block: its last voxels along an axis where it lies below the block, its first where
/// above, all of them where level with it.
const std::array<VoxelBlock::Mask, 27> &layersBeside()
{
    static const std::array<VoxelBlock::Mask, 27> layers = [] {
        std::array<VoxelBlock::Mask, 27> l{};
        for (int k = 0; k < 27; ++k) {
            const glm::ivec3 d = neighbourOffset(k);
            for (int v = 0; v < VoxelBlock::Size; ++v) {
                const glm::ivec3 p = VoxelBlock::localOf(v);
                auto in = [](int c, int e) { return e < 0 ? c == 7 : e > 0 ? c == 0 : true; };
                if (k != 13 && in(p.x, d.x) && in(p.y, d.y) && in(p.z, d.z))
                    l[std::size_t(k)][std::size_t(v >> 6)] |= std::uint64_t(1) << (v & 63);
            }
        }
        return l;
    }();
    return layers;
}

/// Whether @p a and @p b share a voxel.
bool overlaps(const VoxelBlock::Mask &a, const VoxelBlock::Mask &b)
{
    std::uint64_t any = 0;
    for (std::size_t w = 0; w < a.size(); ++w)
        any |= a[w] & b[w];
    return any != 0;
}

/// The smallest and largest local coordinates of the voxels of @p mask (not empty).
std::pair<glm::ivec3, glm::ivec3> boundsOf(const VoxelBlock::Mask &mask)
{
    std::uint64_t any = 0;
    int x0 = 8, x1 = -1;
    for (int x = 0; x < 8; ++x)
        if (mask[std::size_t(x)]) {
            any |= mask[std::size_t(x)];
            x0 = std::min(x0, x), x1 = x;
        }
    unsigned ys = 0, zs = 0;
    for (int y = 0; y < 8; ++y) {
        const unsigned row = unsigned(any >> (8 * y)) & 0xffu;
        ys |= unsigned(row != 0) << y;
        zs |= row;
    }
    return {{x0, std::countr_zero(ys), std::countr_zero(zs)}, {x1, 7 - std::countl_zero(std::uint8_t(ys)), 7 - std::countl_zero(std::uint8_t(zs))}};
}

/// The blocks of a grid by origin, in an open-addressed table at most half full: the grown
/// layout looks up 26 neighbours of every block, which VoxelGrid::findBlock()'s node-based
/// map answers at a cache miss each.
class BlockTable
{
public:
    explicit BlockTable(const std::vector<std::unique_ptr<VoxelBlock>> &blocks)
    {
        std::size_t size = 16;
        while (size < 2 * blocks.size())
            size *= 2;
        m_shift = 64 - std::countr_zero(size);
        m_slots.resize(size);
        for (const auto &b : blocks) {
            std::size_t s = slotOf(keyOf(b->origin()));
            while (m_slots[s].block)
                s = (s + 1) & (size - 1);
            m_slots[s] = {keyOf(b->origin()), b.get()};
        }
    }
    /// The block at @p origin and its 26 neighbours.
    Neighbours neighbours(const glm::ivec3 &origin) const
    {
        Neighbours n;
        for (int k = 0; k < 27; ++k)
            n[std::size_t(k)] = find(origin + VoxelBlock::Dim * neighbourOffset(k));
        return n;
    }
    const VoxelBlock *find(const glm::ivec3 &origin) const
    {
        const std::uint64_t key = keyOf(origin);
        for (std::size_t s = slotOf(key);; s = (s + 1) & (m_slots.size() - 1)) {
            if (!m_slots[s].block || m_slots[s].key == key)
                return m_slots[s].block;
        }
    }

    /// 21 bits an axis of block coordinates, biased: origins within +-2^23, in z, y, x order.
    static std::uint64_t keyOf(const glm::ivec3 &o)
    {
        auto part = [](int v) { return std::uint64_t(std::uint32_t((v >> VoxelBlock::Log2Dim) + (1 << 20)) & 0x1fffffu); };
        return (part(o.x) << 42) | (part(o.y) << 21) | part(o.z);
    }
    static glm::ivec3 originOf(std::uint64_t key)
    {
        auto part = [](std::uint64_t k) { return (int(k & 0x1fffffu) - (1 << 20)) * VoxelBlock::Dim; };
        return {part(key >> 42), part(key >> 21), part(key)};
    }

private:
    std::size_t slotOf(std::uint64_t key) const { return std::size_t((key * 0x9e3779b97f4a7c15ull) >> m_shift); }
    struct Slot { std::uint64_t key = 0; const VoxelBlock *block = nullptr; };
    std::vector<Slot> m_slots;
    int m_shift = 60;
};

/// @brief The blocks in the order a 5-4-3 tree stores its leaves: root children by origin
/// (x, then y, then z), then each internal node's children by offset (x-major). A tile
/// block (VoxelBlock::isTile()) is no leaf: it is an active tile of its internal node.
///
/// grown(): the same grid grown by one voxel all round, for the colour grid. Each voxel next
/// to the grid's voxels (a face, an edge or a corner away) gets a colour too, its
/// neighbours', so that a reader that filters colours trilinearly (Blender, Houdini) does not
/// mix the surface's colour with the black beyond it. Only masks are kept (64 bytes a leaf)
/// and a table of the grid's blocks (BlockTable); the colours are made as the leaves are
/// encoded, from the grid.
class TreeLayout
{
public:
    struct Node4 { std::uint32_t offset; std::size_t begin, end; std::vector<const VoxelBlock *> tiles; }; // leaves [begin, end)
    struct Node5 { glm::ivec3 origin; std::vector<Node4> children; };

    static std::uint32_t childOffset(const glm::ivec3 &c, int log2Dim, int childTotal)
    {
        const int dimMask = (1 << (log2Dim + childTotal)) - 1;
        const glm::ivec3 i = (c & dimMask) >> childTotal;
        return std::uint32_t((i.x << (2 * log2Dim)) | (i.y << log2Dim) | i.z);
    }

    explicit TreeLayout(const VoxelGrid &grid) : voxels(grid.voxelCount()), bounds(grid.activeBounds())
    {
        std::vector<Keyed> keyed;
        keyed.reserve(grid.blocks().size());
        for (const auto &b : grid.blocks())
            keyed.push_back(keyOf(b->origin(), b.get(), 0));
        arrange(keyed);
    }

    /// @brief The layout of @p grid grown by one voxel (see above); between its passes it asks
    /// @p interrupter whether to stop, and throws WriteCancelled.
    static std::unique_ptr<TreeLayout> grown(const VoxelGrid &grid, Interrupter &interrupter);

    std::size_t leafCount() const { return leaves.size(); }
    /// grown(): the colour of every voxel, where the grid has one.
    const std::optional<Rgba8> &oneColour() const { return m_oneColour; }
    glm::ivec3 origin(std::size_t i) const { return m_table ? m_origins[m_order[i]] : leaves[i]->origin(); }
    const VoxelBlock::Mask &mask(std::size_t i) const { return m_table ? m_masks[m_order[i]] : leaves[i]->mask(); }
    /// @brief Calls @p f(attributes) for each voxel of leaf @p i, in offset order (grown: only
    /// the colour is meant; see above).
    template<typename F>
    void forEachVoxel(std::size_t i, const F &f) const
    {
        if (!m_table) {
            leaves[i]->forEachOn([&](int, const VoxelAttributes &a) { f(a); });
            return;
        }
        forEachGrownVoxel(i, f);
    }

    std::vector<const VoxelBlock *> leaves; ///< the grid's block at each leaf (grown: null where it has none)
    std::vector<Node5> roots;
    std::uint64_t voxels = 0;
    std::optional<std::pair<glm::ivec3, glm::ivec3>> bounds;

private:
    TreeLayout() = default;
    struct Keyed { std::array<int, 5> key; const VoxelBlock *block; std::size_t grownIndex; };
    static Keyed keyOf(const glm::ivec3 &o, const VoxelBlock *block, std::size_t grownIndex)
    {
        const glm::ivec3 root = o & ~((1 << Node5Total) - 1);
        return {{root.x, root.y, root.z, int(childOffset(o, Log2Node5, Node4Total)), int(childOffset(o, Log2Node4, Log2Leaf))}, block, grownIndex};
    }
    /// Sorts @p keyed into the tree's order and lays out roots, nodes, leaves and tiles.
    void arrange(std::vector<Keyed> &keyed)
    {
        tbb::parallel_sort(keyed.begin(), keyed.end(), [](const Keyed &a, const Keyed &b) { return a.key < b.key; });
        leaves.reserve(keyed.size());
        for (std::size_t i = 0; i < keyed.size(); ++i) {
            const auto &k = keyed[i].key;
            const glm::ivec3 root(k[0], k[1], k[2]);
            if (roots.empty() || roots.back().origin != root)
                roots.push_back({root, {}});
            auto &children = roots.back().children;
            if (children.empty() || children.back().offset != std::uint32_t(k[3]))
                children.push_back({std::uint32_t(k[3]), leaves.size(), leaves.size(), {}});
            if (keyed[i].block && keyed[i].block->isTile()) {
                children.back().tiles.push_back(keyed[i].block);
                continue;
            }
            leaves.push_back(keyed[i].block);
            if (m_table)
                m_order.push_back(keyed[i].grownIndex);
            children.back().end = leaves.size();
        }
    }
    template<typename F>
    void forEachGrownVoxel(std::size_t i, const F &f) const;

    // grown(): the grid's blocks by origin, and for each leaf (through m_order) its origin and
    // mask.
    std::unique_ptr<BlockTable> m_table;
    std::optional<Rgba8> m_oneColour; // the colour of every voxel, where they have one
    std::vector<std::size_t> m_order;
    std::vector<glm::ivec3> m_origins;
    std::vector<VoxelBlock::Mask> m_masks;
};

/// The voxels of block @p n[13] and of every cell next to one of the grid's voxels (26
/// neighbours), as a block mask: the box dilation of the occupancy, done on whole
/// mask words (word x, byte y, bit z) along z, then y, then x, with the neighbour blocks'
/// words carried across each face.
VoxelBlock::Mask grownMask(const Neighbours &n)
{
    constexpr std::uint64_t Z0 = 0x0101010101010101ull, Z7 = 0x8080808080808080ull;
    auto word = [&](int bx, int by, int bz, int x) -> std::uint64_t {
        const VoxelBlock *b = n[std::size_t((bx + 1) * 9 + (by + 1) * 3 + (bz + 1))];
        return b ? b->mask()[std::size_t(x)] : 0u;
    };
    // Word x of the column of blocks at (bx, by), dilated along z.
    auto alongZ = [&](int bx, int by, int x) {
        const std::uint64_t w = word(bx, by, 0, x);
        return w | ((w << 1) & ~Z0) | ((w >> 1) & ~Z7) | ((word(bx, by, -1, x) >> 7) & Z0) | ((word(bx, by, 1, x) << 7) & Z7);
    };
    // ... and along y (a byte is a y row).
    auto alongZY = [&](int bx, int x) {
        const std::uint64_t w = alongZ(bx, 0, x);
        return w | (w << 8) | (w >> 8) | (alongZ(bx, -1, x) >> 56) | (alongZ(bx, 1, x) << 56);
    };
    std::array<std::uint64_t, 10> zy{}; // x from -1 to 8
    zy[0] = alongZY(-1, 7);
    for (int x = 0; x < 8; ++x)
        zy[std::size_t(x + 1)] = alongZY(0, x);
    zy[9] = alongZY(1, 0);
    VoxelBlock::Mask out{};
    for (std::size_t x = 0; x < 8; ++x)
        out[x] = zy[x] | zy[x + 1] | zy[x + 2];
    return out;
}

/// The colour all of @p grid's voxels have, if they have one (a mesh without textures).
std::optional<Rgba8> oneColourOf(const VoxelGrid &grid)
{
    const auto &all = grid.blocks();
    const auto front = std::find_if(all.begin(), all.end(), [](const auto &b) { return !b->isEmpty(); });
    if (front == all.end())
        return std::nullopt;
    const VoxelBlock::Mask &m = (*front)->mask();
    const auto word = std::find_if(m.begin(), m.end(), [](std::uint64_t w) { return w != 0; });
    const Rgba8 colour = (*front)->find(int(64 * (word - m.begin())) + std::countr_zero(*word))->colour;
    std::atomic<bool> differs{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, all.size()), [&](const tbb::blocked_range<std::size_t> &r) {
        for (std::size_t i = r.begin(); i != r.end() && !differs.load(std::memory_order_relaxed); ++i) {
            const VoxelBlock &b = *all[i];
            bool other = b.sharedCount() > 0 && !(b.sharedValue().colour == colour);
            for (const VoxelAttributes &a : b.attributes())
                other = other || !(a.colour == colour);
            if (other)
                differs = true;
        }
    });
    return differs ? std::nullopt : std::optional<Rgba8>(colour);
}

std::unique_ptr<TreeLayout> TreeLayout::grown(const VoxelGrid &grid, Interrupter &interrupter)
{
    auto check = [&] {
        if (interrupter.wasInterrupted(0))
            throw WriteCancelled{};
    };
    auto layout = std::unique_ptr<TreeLayout>(new TreeLayout);
    const auto &all = grid.blocks();
    layout->m_table = std::make_unique<BlockTable>(all);
    layout->m_oneColour = oneColourOf(grid);
    const BlockTable &table = *layout->m_table;
    // The candidate leaves: the grid's blocks that are no tile (a solid's tiles stay tiles),
    // then the empty blocks beside them that get a voxel: those beside a block with voxels
    // in its layer towards them (layersBeside()). Found in parallel: a solid's tiles are many.
    std::vector<std::size_t> blocks, tiles;
    for (std::size_t i = 0; i < all.size(); ++i)
        (all[i]->isTile() ? tiles : blocks).push_back(i);
    const auto &layers = layersBeside();
    tbb::enumerable_thread_specific<std::vector<std::uint64_t>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, all.size()), [&](const tbb::blocked_range<std::size_t> &r) {
        std::vector<std::uint64_t> &mine = found.local();
        for (std::size_t i = r.begin(); i != r.end(); ++i)
            for (int k = 0; k < 27; ++k) {
                const glm::ivec3 e = all[i]->origin() + VoxelBlock::Dim * neighbourOffset(k);
                if (k != 13 && overlaps(all[i]->mask(), layers[std::size_t(26 - k)]) && !table.find(e))
                    mine.push_back(BlockTable::keyOf(e));
            }
    });
    check();
    std::vector<std::uint64_t> empty;
    for (const auto &v : found)
        empty.insert(empty.end(), v.begin(), v.end());
    tbb::parallel_sort(empty.begin(), empty.end());
    empty.erase(std::unique(empty.begin(), empty.end()), empty.end());
    check();
    const std::size_t own = blocks.size(), total = own + empty.size();
    layout->m_origins.resize(total);
    layout->m_masks.resize(total);
    tbb::parallel_for(std::size_t(0), total, [&](std::size_t i) {
        const glm::ivec3 o = i < own ? all[blocks[i]]->origin() : BlockTable::originOf(empty[i - own]);
        layout->m_origins[i] = o;
        layout->m_masks[i] = grownMask(table.neighbours(o));
    });
    check();
    std::vector<Keyed> keyed;
    keyed.reserve(tiles.size() + total);
    glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    for (std::size_t t : tiles) {
        layout->voxels += VoxelBlock::Size;
        lo = glm::min(lo, all[t]->origin()), hi = glm::max(hi, all[t]->origin() + VoxelBlock::Dim - 1);
        keyed.push_back(keyOf(all[t]->origin(), all[t].get(), 0));
    }
    for (std::size_t i = 0; i < total; ++i) {
        layout->voxels += std::uint64_t(VoxelBlock::countOf(layout->m_masks[i])); // none is empty
        const auto [first, last] = boundsOf(layout->m_masks[i]);
        lo = glm::min(lo, layout->m_origins[i] + first), hi = glm::max(hi, layout->m_origins[i] + last);
        keyed.push_back(keyOf(layout->m_origins[i], i < own ? all[blocks[i]].get() : nullptr, i));
    }
    if (layout->voxels)
        layout->bounds = std::pair{lo, hi};
    layout->arrange(keyed);
    return layout;
}

/// A leaf and a voxel all round, 10^3 cells at (x + 1) * 100 + (y + 1) * 10 + z + 1, as the
/// grown layout makes its colours: slot[c] is 0 where the grid has no voxel, else the index
/// of its colour in colours (colours[0] is none, so a sum over neighbours needs no branch).
/// Filled from the leaf's block and the layers of its 26 neighbours beside it.
struct LeafCells
{
    std::array<std::uint16_t, 1000> slot{};
    std::array<std::uint32_t, 1001> colours; // packRgba8()
    std::uint16_t used = 0;
    std::array<const VoxelAttributes *, VoxelBlock::Size> own; // the leaf's voxels, by offset

    static std::size_t cellOf(const glm::ivec3 &l) { return std::size_t((l.x + 1) * 100 + (l.y + 1) * 10 + (l.z + 1)); }

    explicit LeafCells(const Neighbours &n)
    {
        colours[0] = 0;
        if (const VoxelBlock *block = n[13])
            block->forEachOn([&](int v, const VoxelAttributes &a) {
                slot[cellOf(VoxelBlock::localOf(v))] = ++used;
                colours[used] = packRgba8(a.colour);
                own[std::size_t(v)] = &a;
            });
        const std::array<VoxelBlock::Mask, 27> &layers = layersBeside();
        for (int k = 0; k < 27; ++k) {
            const VoxelBlock *b = n[std::size_t(k)];
            if (!b || k == 13)
                continue;
            const glm::ivec3 d = VoxelBlock::Dim * neighbourOffset(k);
            const VoxelBlock::Mask &layer = layers[std::size_t(k)];
            for (std::size_t w = 0; w < layer.size(); ++w)
                for (std::uint64_t bits = b->mask()[w] & layer[w]; bits; bits &= bits - 1) {
                    const int v = int(64 * w) + std::countr_zero(bits);
                    slot[cellOf(VoxelBlock::localOf(v) + d)] = ++used;
                    colours[used] = packRgba8(b->find(v)->colour);
                }
        }
    }

    /// Whether every voxel here has one colour (colours[1]).
    bool oneColour() const
    {
        for (std::uint16_t k = 2; k <= used; ++k)
            if (colours[k] != colours[1])
                return false;
        return true;
    }

    /// The mean colour of the nearest voxels to cell @p c: its faces' first, then its edges',
    /// then its corners' (divided by multiplying: (s * ceil(2^20 / n)) >> 20 is s / n for every
    /// sum here).
    Rgba8 meanAround(std::size_t c) const
    {
        static constexpr auto rings = [] {
            std::array<std::array<int, 12>, 3> r{};
            std::array<std::size_t, 3> k{};
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz)
                        if (const int ring = (dx != 0) + (dy != 0) + (dz != 0))
                            r[std::size_t(ring - 1)][k[std::size_t(ring - 1)]++] = dx * 100 + dy * 10 + dz;
            return r;
        }();
        static constexpr std::array<int, 3> ringSizes{6, 12, 8};
        static constexpr auto inverse = [] {
            std::array<std::uint64_t, 27> v{};
            for (std::uint64_t n = 1; n < 27; ++n)
                v[n] = ((std::uint64_t(1) << 20) + n - 1) / n;
            return v;
        }();
        // Red and blue, green and alpha summed in 16-bit lanes (26 * 255 fits).
        std::uint32_t redBlue = 0, greenAlpha = 0, count = 0;
        for (std::size_t ring = 0; ring < 3 && !count; ++ring)
            for (int k = 0; k < ringSizes[ring]; ++k) {
                const std::uint16_t s = slot[std::size_t(std::ptrdiff_t(c) + rings[ring][std::size_t(k)])];
                const std::uint32_t rgba = colours[s];
                redBlue += rgba & 0x00ff00ffu;
                greenAlpha += (rgba >> 8) & 0x00ff00ffu;
                count += s != 0;
            }
        if (!count)
            return Rgba8{};
        auto mean = [&](std::uint32_t s) { return std::uint32_t(((s + count / 2) * inverse[count]) >> 20); };
        return unpackRgba8(mean(redBlue & 0xffffu) | mean(greenAlpha & 0xffffu) << 8 | mean(redBlue >> 16) << 16 | mean(greenAlpha >> 16) << 24);
    }
};

template<typename F>
void TreeLayout::forEachGrownVoxel(std::size_t i, const F &f) const
{
    // (A grid of one colour never gets here: its leaves are SameBlocks' copies.)
    const VoxelBlock::Mask &m = m_masks[m_order[i]];
    const LeafCells cells(m_table->neighbours(m_origins[m_order[i]]));
    const bool oneColour = cells.oneColour(); // then so has every cell
    VoxelAttributes same;
    same.colour = unpackRgba8(cells.colours[1]);
    for (std::size_t w = 0; w < m.size(); ++w)
        for (std::uint64_t bits = m[w]; bits; bits &= bits - 1) {
            const int v = int(64 * w) + std::countr_zero(bits);
            const std::size_t c = LeafCells::cellOf(VoxelBlock::localOf(v));
            if (cells.slot[c]) {
                f(*cells.own[std::size_t(v)]);
            } else if (oneColour) {
                f(same);
            } else {
                VoxelAttributes a;
                a.colour = cells.meanAround(c);
                f(a);
            }
        }
}

template<int Log2Dim>
struct NodeMask
{
    std::array<std::uint64_t, std::size_t(1) << (3 * Log2Dim - 6)> words{};
    void setOn(std::uint32_t i) { words[i >> 6] |= std::uint64_t(1) << (i & 63); }
    void writeTo(std::string &out) const { out.append(reinterpret_cast<const char *>(words.data()), sizeof words); }
};

void putLeafMask(std::string &out, const VoxelBlock::Mask &mask)
{
    static_assert(sizeof(VoxelBlock::Mask) == 64);
    out.append(reinterpret_cast<const char *>(mask.data()), sizeof(VoxelBlock::Mask));
}

/// Progress of the leaf pass over all grids of one file, checked between batches.
struct WriteProgress
{
    Interrupter &interrupter;
    std::size_t total = 1, done = 0;
    void advance(std::size_t n)
    {
        done += n;
        if (interrupter.wasInterrupted(int(100 * done / std::max<std::size_t>(1, total))))
            throw WriteCancelled{};
    }
};

/// What a channel's value depends on. Where every voxel of a grid gives one value (the
/// density; the colour of a grid of one colour), the leaves are encoded once per voxel count.
enum class Depends { Nothing, Colour, Attributes };

/// One output grid: name, OpenVDB type name, class and vector type, and the value of a voxel.
template<typename ValueT, typename F>
struct Channel
{
    std::string name;
    const char *type;
    const char *gridClass;  // or nullptr
    const char *vectorType; // or nullptr
    Depends depends;
    F value;
};

template<typename ValueT, typename F>
Channel<ValueT, F> channel(std::string name, const char *type, const char *gridClass, const char *vectorType, Depends depends, F value)
{
    return {std::move(name), type, gridClass, vectorType, depends, std::move(value)};
}

/// @brief The value of a grid's "file_delayed_load" metadata: per leaf its kind byte and the
/// byte count of its compressed values, each array Blosc-compressed where that makes it
/// smaller. With @p compressSizes false the sizes are stored as they are: the longest the
/// value can be for this many leaves, whatever the sizes.
std::string delayedLoadValue(const std::vector<std::int8_t> &kinds, const std::vector<std::int64_t> &sizes, bool compressSizes)
{
    std::string out;
    if (kinds.empty())
        return out;
    put(out, std::uint32_t(kinds.size()));
    auto array = [&](const void *data, std::size_t bytes, bool compress) {
        std::string frame;
        if (compress && bloscArray(data, bytes, frame)) {
            put(out, std::uint32_t(frame.size()));
            out += frame;
        } else {
            put(out, std::uint32_t(0));
            out.append(static_cast<const char *>(data), bytes);
        }
    };
    array(kinds.data(), kinds.size(), true);
    array(sizes.data(), sizes.size() * sizeof(std::int64_t), compressSizes);
    return out;
}

/// Leaves a task encodes (and a part of the output holds).
constexpr std::size_t LeavesPerPart = 64;

/// The compressed values of a leaf of n voxels that all hold one value, per n, each made
/// once (by whichever thread asks first).
class SameBlocks
{
public:
    template<typename ValueT>
    const std::string &of(int count, const ValueT &value)
    {
        Entry &e = m_entries[std::size_t(count)];
        std::call_once(e.once, [&] {
            const std::vector<ValueT> values(std::size_t(count), value);
            putBloscBlock(e.bytes, values.data(), values.size() * sizeof(ValueT));
        });
        return e.bytes;
    }

private:
    struct Entry { std::once_flag once; std::string bytes; };
    std::array<Entry, VoxelBlock::Size + 1> m_entries;
};

/// @brief Leaves [first, last) of a grid's leaf buffers as Tree::writeBuffers() writes them,
/// encoded in parallel, in parts of LeavesPerPart leaves.
///
/// Per leaf: the value mask, the kind byte (all inactive values are the background), then
/// the active values in mask order through putBloscBlock(). Each leaf's compressed size
/// goes to @p sizes, for the grid's "file_delayed_load" metadata.
///
/// With @p same, every voxel's value is that: a leaf's compressed values depend on its voxel
/// count alone, and each count is compressed once (@p sameBlocks, kept between batches).
template<typename ValueT, typename F>
std::vector<std::string> encodeLeaves(const TreeLayout &layout, std::size_t first, std::size_t last, const F &value,
                                      const std::optional<ValueT> &same, SameBlocks &sameBlocks, std::vector<std::int64_t> &sizes)
{
    std::vector<std::string> parts((last - first + LeavesPerPart - 1) / LeavesPerPart);
    if (same) {
        tbb::parallel_for(std::size_t(0), parts.size(), [&](std::size_t p) {
            std::string &bytes = parts[p];
            for (std::size_t i = first + p * LeavesPerPart, end = std::min(last, i + LeavesPerPart); i < end; ++i) {
                putLeafMask(bytes, layout.mask(i));
                put(bytes, NoMaskOrInactiveValues);
                const std::string &block = sameBlocks.of(VoxelBlock::countOf(layout.mask(i)), *same);
                bytes += block;
                sizes[i] = std::int64_t(block.size());
            }
        });
        return parts;
    }
    tbb::parallel_for(std::size_t(0), parts.size(), [&](std::size_t p) {
        // Encoded in a buffer each thread keeps, then copied at its size: appending to the
        // part itself grows it by doubling, to up to twice its bytes.
        thread_local std::string bytes;
        bytes.clear();
        std::vector<ValueT> values;
        values.reserve(VoxelBlock::Size);
        for (std::size_t i = first + p * LeavesPerPart, end = std::min(last, i + LeavesPerPart); i < end; ++i) {
            putLeafMask(bytes, layout.mask(i));
            put(bytes, NoMaskOrInactiveValues);
            values.clear();
            layout.forEachVoxel(i, [&](const VoxelAttributes &a) { values.push_back(value(a)); });
            const std::size_t start = bytes.size();
            putBloscBlock(bytes, values.data(), values.size() * sizeof(ValueT));
            sizes[i] = std::int64_t(bytes.size() - start);
        }
        parts[p].assign(bytes);
    });
    return parts;
}

/// Tree::writeTopology(): buffer count, root background, no tiles, the root's children, and
/// depth first each internal node's child and value masks, its active tile values (inactive
/// ones are all background: kind byte, then the active values in offset order as a Blosc
/// block), then its children; a leaf is its mask. Tiles are 8^3 tiles of the lower internal
/// nodes, one per tile block.
template<typename ValueT, typename F, typename Spill>
void putTopology(std::string &out, const TreeLayout &layout, const F &value, Spill &&spill)
{
    put(out, std::int32_t(1));
    put(out, ValueT{});
    put(out, std::uint32_t(0));
    put(out, std::uint32_t(layout.roots.size()));
    const ValueT none{};
    std::vector<ValueT> tileValues;
    for (const auto &root : layout.roots) {
        put(out, std::int32_t(root.origin.x)), put(out, std::int32_t(root.origin.y)), put(out, std::int32_t(root.origin.z));
        NodeMask<Log2Node5> child5;
        for (const auto &n4 : root.children)
            child5.setOn(n4.offset);
        child5.writeTo(out);
        NodeMask<Log2Node5>().writeTo(out);
        put(out, NoMaskOrInactiveValues);
        putBloscBlock(out, &none, 0);
        for (const auto &n4 : root.children) {
            NodeMask<Log2Node4> child4, tiles4;
            for (std::size_t i = n4.begin; i != n4.end; ++i)
                child4.setOn(TreeLayout::childOffset(layout.origin(i), Log2Node4, Log2Leaf));
            tileValues.clear();
            for (const VoxelBlock *t : n4.tiles) {
                tiles4.setOn(TreeLayout::childOffset(t->origin(), Log2Node4, Log2Leaf));
                tileValues.push_back(value(t->tileValue()));
            }
            child4.writeTo(out);
            tiles4.writeTo(out);
            put(out, NoMaskOrInactiveValues);
            putBloscBlock(out, tileValues.empty() ? &none : tileValues.data(), tileValues.size() * sizeof(ValueT));
            for (std::size_t i = n4.begin; i != n4.end; ++i)
                putLeafMask(out, layout.mask(i));
            spill(out);
        }
    }
}

std::string randomUuid()
{
    std::random_device rd;
    std::mt19937_64 rng((std::uint64_t(rd()) << 32) ^ rd());
    std::array<std::uint8_t, 16> u;
    for (auto &b : u)
        b = std::uint8_t(rng());
    u[6] = std::uint8_t((u[6] & 0x0f) | 0x40); // version 4
    u[8] = std::uint8_t((u[8] & 0x3f) | 0x80); // RFC 4122 variant
    static const char hex[] = "0123456789abcdef";
    std::string s;
    for (int i = 0; i < 16; ++i) {
        if (i == 4 || i == 6 || i == 8 || i == 10)
            s += '-';
        s += hex[u[std::size_t(i)] >> 4];
        s += hex[u[std::size_t(i)] & 15];
    }
    return s;
}

/// @brief Writes the file as io::Archive::write() does (seekable, no statistics pass): the
/// header, file metadata, grid count, then per grid its descriptor (name, type, no instance
/// parent, three stream offsets patched afterwards), compression flags, metadata, transform,
/// topology and leaf buffers. The tests check the bytes against OpenVDB's own writer.
class Writer
{
public:
    /// @p fileEnd: the furthest any grid of the file has written, shared by the writers of
    /// one file's grid sets.
    Writer(QIODevice &device, const VoxelGrid &grid, const TreeLayout &layout, WriteProgress &progress, qint64 &fileEnd)
        : m_device(device), m_grid(grid), m_layout(layout), m_progress(progress), m_fileEnd(fileEnd)
    {
    }

    void writeHeader(const MetaMap &fileMeta, int gridCount)
    {
        std::string out;
        put(out, Magic);
        put(out, FileVersion);
        put(out, LibraryMajor);
        put(out, LibraryMinor);
        put(out, char(1)); // has grid offsets
        out += randomUuid();
        fileMeta.writeTo(out);
        put(out, std::int32_t(gridCount));
        writeBytes(out);
    }

    /// @brief Writes one grid without holding its tree or its leaf buffers: the head before
    /// the tree (descriptor, compression, metadata, transform) holds the leaves' compressed
    /// sizes, known only once they are encoded. So the topology and the buffers are written
    /// first, as they are made, after room for the longest head the grid can have (its sizes
    /// stored raw); then the head goes in front and what follows is moved down next to it,
    /// for the same bytes as OpenVDB's.
    template<typename ValueT, typename F>
    void writeGrid(const Channel<ValueT, F> &ch)
    {
        const std::size_t n = m_layout.leafCount();
        const std::vector<std::int8_t> kinds(n, NoMaskOrInactiveValues);
        std::vector<std::int64_t> sizes(n, 0);
        const qint64 start = m_device.pos();
        std::size_t offsetsAt = 0;
        auto head = [&](bool compressSizes) {
            std::string out;
            putString(out, ch.name);
            putString(out, ch.type);
            putString(out, ""); // instance parent
            offsetsAt = out.size();
            out.append(3 * sizeof(std::int64_t), '\0'); // the grid's, its buffers' and its end's positions
            put(out, CompressBlosc | CompressActiveMask);
            MetaMap meta;
            meta.string("name", ch.name);
            if (ch.gridClass)
                meta.string("class", ch.gridClass);
            if (ch.vectorType)
                meta.string("vector_type", ch.vectorType);
            // What OpenVDB's statistics pass would add (it walks every voxel of every grid).
            if (m_layout.bounds) {
                meta.vec3i("file_bbox_min", m_layout.bounds->first);
                meta.vec3i("file_bbox_max", m_layout.bounds->second);
                meta.int64("file_voxel_count", std::int64_t(m_layout.voxels));
            }
            meta.raw("file_delayed_load", "__delayedload", delayedLoadValue(kinds, sizes, compressSizes));
            meta.writeTo(out);
            const GridSpec &spec = m_grid.spec();
            // OpenVDB's index (i, j, k) is the centre of voxel (i, j, k).
            putTransform(out, spec.voxelSize, spec.origin + 0.5 * spec.voxelSize);
            return out;
        };
        const qint64 room = qint64(head(false).size());
        seekTo(start + room);
        std::string out;
        putTopology<ValueT>(out, m_layout, ch.value, [this](std::string &bytes) { flushWhenFull(m_device, bytes); });
        writeBytes(out);
        const qint64 blocksFrom = m_device.pos() - room; // where the buffers will be, less the head
        // Leaves encoded at once, between checks for cancelling: at most 4 MiB of them as
        // they are in memory, so at most that compressed.
        constexpr std::size_t LeafBytes = sizeof(VoxelBlock::Mask) + 1 + sizeof(std::int64_t) + VoxelBlock::Size * sizeof(ValueT) + BLOSC_MAX_OVERHEAD;
        constexpr std::size_t Batch = std::max(LeavesPerPart, (std::size_t(4) << 20) / LeafBytes / LeavesPerPart * LeavesPerPart);
        std::optional<ValueT> same;
        if (ch.depends == Depends::Nothing)
            same = ch.value(VoxelAttributes{});
        else if (ch.depends == Depends::Colour && m_layout.oneColour()) {
            VoxelAttributes a;
            a.colour = *m_layout.oneColour();
            same = ch.value(a);
        }
        const auto sameBlocks = std::make_unique<SameBlocks>();
        for (std::size_t first = 0; first < n; first += Batch) {
            const std::size_t last = std::min(n, first + Batch);
            for (const std::string &part : encodeLeaves<ValueT>(m_layout, first, last, ch.value, same, *sameBlocks, sizes))
                writeBytes(part);
            m_progress.advance(last - first);
        }
        const qint64 written = m_device.pos();
        m_fileEnd = std::max(m_fileEnd, written);

        std::string h = head(true);
        const qint64 shift = room - qint64(h.size()); // >= 0: compressed sizes are smaller, or raw
        const qint64 endPos = written - shift;
        std::string offsets;
        put(offsets, std::int64_t(start) + qint64(offsetsAt) + qint64(3 * sizeof(std::int64_t))); // the grid: compression flags on
        put(offsets, std::int64_t(blocksFrom + qint64(h.size())));
        put(offsets, std::int64_t(endPos));
        h.replace(offsetsAt, offsets.size(), offsets);
        if (shift > 0)
            moveDown(start + room, start + qint64(h.size()), written - (start + room));
        seekTo(start);
        writeBytes(h);
        seekTo(endPos);
    }

    /// @brief Ends the file where the last grid ended: a grid moved down leaves its old tail
    /// past it.
    void finish()
    {
        const qint64 end = m_device.pos();
        if (m_fileEnd <= end)
            return;
        if (::ftruncate(fileHandle(), end) != 0)
            throw std::runtime_error(std::string("cannot end the file: ") + std::strerror(errno));
    }

private:
    void writeBytes(const std::string &bytes) { writeAll(m_device, bytes); }
    void seekTo(qint64 pos)
    {
        if (!m_device.seek(pos))
            throw std::runtime_error("cannot seek in the file");
    }

    /// @brief The file's descriptor, with what the device buffered written out first (for
    /// moving data within the file and cutting it, which QIODevice cannot do).
    int fileHandle()
    {
        auto *file = qobject_cast<QFileDevice *>(&m_device);
        if (!file || file->handle() < 0)
            throw std::runtime_error("cannot move data within the file: it is not a plain file");
        if (!file->flush())
            throw std::runtime_error(file->errorString().toStdString());
        return file->handle();
    }

    /// @brief Moves @p size bytes of the file from @p from down to @p to (< from), a MiB at a
    /// time, front to back: each piece is read before anything is written over it.
    void moveDown(qint64 from, qint64 to, qint64 size)
    {
        const int fd = fileHandle();
        std::vector<char> piece(std::size_t(1) << 20);
        for (qint64 done = 0; done < size;) {
            const std::size_t want = std::size_t(std::min<qint64>(size - done, qint64(piece.size())));
            std::size_t got = 0;
            while (got < want) {
                const ssize_t r = ::pread(fd, piece.data() + got, want - got, off_t(from + done + qint64(got)));
                if (r < 0 && errno == EINTR)
                    continue;
                if (r <= 0)
                    throw std::runtime_error(std::string("cannot read back the file: ") + (r < 0 ? std::strerror(errno) : "it is shorter than written"));
                got += std::size_t(r);
            }
            for (std::size_t wrote = 0; wrote < want;) {
                const ssize_t w = ::pwrite(fd, piece.data() + wrote, want - wrote, off_t(to + done + qint64(wrote)));
                if (w < 0 && errno == EINTR)
                    continue;
                if (w <= 0)
                    throw std::runtime_error(w < 0 ? std::strerror(errno) : "write error");
                wrote += std::size_t(w);
            }
            done += qint64(want);
        }
    }

    QIODevice &m_device;
    const VoxelGrid &m_grid;
    const TreeLayout &m_layout;
    WriteProgress &m_progress;
    qint64 &m_fileEnd;
};

struct Vec3s { float x, y, z; };
struct Vec3i { std::int32_t x, y, z; };

} // namespace

void VdbFormat::setOpenVdb(const OpenVdb &functions)
{
    std::lock_guard lock(g_openVdbMutex);
    g_openVdb = functions;
}

Result<VdbFormat::OpenVdb> VdbFormat::openVdb()
{
    std::lock_guard lock(g_openVdbMutex);
    if (!g_openVdb.read && !g_moduleTried) {
        g_moduleTried = true;
        const Result<void *> handle = loadModule("libvoxsmith-openvdb.so", "voxsmith_openvdb_version", QStringLiteral("the OpenVDB module"));
        if (!handle) {
            g_moduleError = handle.error();
        } else {
            void (*functions)(OpenVdb *) = nullptr;
            if (resolve(handle.value(), "voxsmith_openvdb_functions", functions))
                functions(&g_openVdb);
            else
                g_moduleError = makeError(Error::Kind::Internal, QStringLiteral("the OpenVDB module lacks an entry point"));
        }
    }
    if (!g_openVdb.read || !g_openVdb.writeLevelSet)
        return g_moduleError;
    return g_openVdb;
}

Result<VdbFileInfo> VdbFormat::inspect(const QString &path)
{
    const Result<OpenVdb> vdb = openVdb();
    if (!vdb)
        return vdb.error();
    if (!vdb->inspect)
        return makeError(Error::Kind::Unsupported, QStringLiteral("this build's OpenVDB side cannot describe files"));
    return vdb->inspect(path);
}

QString VdbFormat::description() const
{
    return QStringLiteral("OpenVDB volumes for Houdini, Blender and renderers: a fog volume with colours, or a level set");
}

QList<FormatOption> VdbFormat::formatOptions() const
{
    FormatOption kind;
    kind.key = QStringLiteral("vdb");
    kind.label = QStringLiteral("Volume");
    kind.help = QStringLiteral("fog (default: density 1 in every voxel, with Cd colours and normals) or levelset "
                               "(a narrow-band signed distance grid 'surface' in mesh units, from the mesh when there is one)");
    kind.tip = QStringLiteral("A fog volume holds density 1 in every voxel, with colours and normals. A level set is the signed "
                              "distance to the surface in mesh units, for remeshing; it is measured from the mesh while the "
                              "voxels are as the mesh gave them, else from the voxels. A mesh with holes gets the inside a solid "
                              "fill finds, its holes closed.");
    kind.values = {QStringLiteral("fog"), QStringLiteral("levelset")};
    kind.valueLabels = {QStringLiteral("Fog volume with colours"), QStringLiteral("Level set (signed distance)")};
    kind.defaultValue = QStringLiteral("fog");
    FormatOption layers;
    layers.key = QStringLiteral("vdb-layers");
    layers.label = QStringLiteral("Layers");
    layers.help = QStringLiteral("for input of several layers: separate (default: a fog volume's grid set per layer, the bottom "
                                 "layer's grids named density, Cd, normal, each other's under its name, as NAME/density; Voxsmith "
                                 "opens them as layers) or merged (the visible layers as one grid set)");
    layers.tip = QStringLiteral("Merged writes what is shown, the visible layers as one volume. One volume per layer writes each "
                                "layer's grids under its name (the bottom layer's with the plain names), hidden ones too, and "
                                "Voxsmith opens the file with its layers.");
    layers.values = {QStringLiteral("merged"), QStringLiteral("separate")};
    layers.valueLabels = {QStringLiteral("Visible layers merged"), QStringLiteral("One volume per layer")};
    layers.defaultValue = QStringLiteral("merged");
    layers.layersOnly = true;
    return {kind, layers};
}

namespace {

int gridsOf(const VoxelGrid &grid, bool exact) { return 1 + int(grid.hasColour()) + int(grid.hasNormals()) + int(exact); }

/// Writes @p sets, each a grid's density, Cd, normal and (@p exact) attribute grids named
/// with its prefix; the file's metadata is the first grid's, with @p extra over it.
Result<void> writeFogSets(const std::vector<VdbFormat::GridSet> &sets, const QString &path, bool exact, Interrupter &interrupter,
                          const QMap<QString, QString> &extra = {})
{
    return writeFile(path, [&](QIODevice &file) {
        if (interrupter.wasInterrupted(0))
            throw WriteCancelled{};
        const VoxelGrid &first = *sets.front().grid;
        // The colours reach one voxel beyond the voxels (TreeLayout::grown()): their own layout.
        std::vector<std::unique_ptr<TreeLayout>> layouts, colourLayouts;
        WriteProgress progress{interrupter};
        int gridCount = 0;
        for (const VdbFormat::GridSet &set : sets) {
            layouts.push_back(std::make_unique<TreeLayout>(*set.grid));
            colourLayouts.push_back(set.grid->hasColour() ? TreeLayout::grown(*set.grid, interrupter) : nullptr);
            gridCount += gridsOf(*set.grid, exact);
            progress.total += layouts.back()->leafCount() * std::size_t(gridsOf(*set.grid, exact) - int(set.grid->hasColour()));
            if (colourLayouts.back())
                progress.total += colourLayouts.back()->leafCount();
            if (interrupter.wasInterrupted(0))
                throw WriteCancelled{};
        }

        MetaMap fileMeta;
        QMap<QString, QString> meta = first.metadata();
        meta.insert(extra);
        for (auto it = meta.cbegin(); it != meta.cend(); ++it)
            fileMeta.string(it.key().toStdString(), it.value().toStdString());
        fileMeta.string("voxsmith_version", VOXSMITH_VERSION);
        fileMeta.vec3i("voxsmith_dims", first.spec().dims);

        qint64 fileEnd = 0;
        for (std::size_t k = 0; k < sets.size(); ++k) {
            const VoxelGrid &grid = *sets[k].grid;
            const std::string &prefix = sets[k].prefix;
            Writer writer(file, grid, *layouts[k], progress, fileEnd);
            if (k == 0)
                writer.writeHeader(fileMeta, gridCount);
            writer.writeGrid(channel<float>(prefix + "density", "Tree_float_5_4_3", "fog volume", nullptr, Depends::Nothing, [](const VoxelAttributes &) { return 1.0f; }));
            if (grid.hasColour()) {
                const auto &lut = srgb8ToLinearTable();
                Writer colours(file, grid, *colourLayouts[k], progress, fileEnd);
                colours.writeGrid(channel<Vec3s>(prefix + "Cd", "Tree_vec3s_5_4_3", nullptr, "invariant", Depends::Colour, [&lut](const VoxelAttributes &a) {
                    return Vec3s{lut[a.colour.r], lut[a.colour.g], lut[a.colour.b]};
                }));
                colourLayouts[k].reset();
            }
            if (grid.hasNormals())
                writer.writeGrid(channel<Vec3s>(prefix + "normal", "Tree_vec3s_5_4_3", nullptr, "covariant normalize", Depends::Attributes, [](const VoxelAttributes &a) {
                    const glm::vec3 n = decodeNormal(a.normal);
                    return Vec3s{n.x, n.y, n.z};
                }));
            if (exact)
                writer.writeGrid(channel<Vec3i>(prefix + VdbFormat::AttributesGrid, "Tree_vec3i_5_4_3", nullptr, nullptr, Depends::Attributes, [](const VoxelAttributes &a) {
                    return Vec3i{std::int32_t(packRgba8(a.colour)), std::int32_t(a.normal), std::int32_t(a.samples)};
                }));
            if (k + 1 == sets.size())
                writer.finish();
        }
    });
}

} // namespace

Result<WriteReport> VdbFormat::write(const VoxelGrid &grid, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing OpenVDB file");
    const QString kind = options.value(QStringLiteral("vdb")).isEmpty() ? QStringLiteral("fog") : options.value(QStringLiteral("vdb"));
    if (kind != QLatin1String("fog") && kind != QLatin1String("levelset"))
        return makeError(Error::Kind::Input, QStringLiteral("a .vdb volume is fog or levelset, not '%1'").arg(kind));
    const Result<OrientedGrid> oriented = OrientedGrid::of(*this, grid, options);
    if (!oriented)
        return oriented.error();
    const VoxelGrid &g = oriented->grid();
    const int fromUp = oriented->modelUpAxis();

    const QString layers = options.value(QStringLiteral("vdb-layers"));
    if (!layers.isEmpty() && layers != QLatin1String("merged") && layers != QLatin1String("separate"))
        return makeError(Error::Kind::Input, QStringLiteral("the layers of a .vdb are merged or separate, not '%1'").arg(layers));
    if (layers == QLatin1String("separate") && options.layers.size() > 1) {
        if (kind != QLatin1String("fog"))
            return makeError(Error::Kind::Input, QStringLiteral("a level set holds the visible layers merged; a grid set per layer is written for fog volumes"));
        return writeLayerSets(options, path, interrupter);
    }
    if (kind == QLatin1String("fog")) {
        Result<void> r = writeFogSets({{std::string(), &g}}, path, m_exact, interrupter);
        if (!r)
            return r.error();
        return WriteReport{{path}, {}, {}};
    }
    const Result<OpenVdb> vdb = openVdb();
    if (!vdb)
        return makeError(vdb.error().kind, QStringLiteral("cannot write a level set: %1").arg(vdb.error().message));
    std::vector<glm::vec3> positions;
    if (options.mesh) {
        positions = options.mesh->positions();
        if (oriented->isTurned())
            for (glm::vec3 &p : positions)
                p = fromUp == 1 ? glm::vec3(p.x, -p.z, p.y) : glm::vec3(p.x, p.z, -p.y);
    }
    Result<QString> levelSet = QString();
    Result<void> r = writeFile(path, [&](QIODevice &file) {
        levelSet = vdb->writeLevelSet(g, options.mesh ? &positions : nullptr, options.mesh ? &options.mesh->indices() : nullptr,
                                      LevelSetHalfWidth, file, interrupter);
        if (!levelSet)
            throw WriteCancelled{}; // abandons the file; what went wrong is levelSet's
    });
    if (!levelSet && levelSet.error().kind != Error::Kind::Cancelled)
        return makeError(levelSet.error().kind, QStringLiteral("cannot write %1: %2").arg(path, levelSet.error().message));
    if (!r)
        return r.error();
    WriteReport report{{path}, {}, {}};
    if (!options.mesh)
        report.warnings << QStringLiteral("the level set was measured from the voxels (no mesh at hand): its surface follows the voxels' faces");
    else if (!levelSet->isEmpty())
        report.notes << levelSet.value();
    return report;
}

Result<WriteReport> VdbFormat::writeLayerSets(const WriteOptions &options, const QString &path, Interrupter &interrupter) const
{
    std::vector<OrientedGrid> oriented;
    for (const WriteLayer &l : options.layers) {
        Result<OrientedGrid> o = OrientedGrid::of(*this, *l.grid, options);
        if (!o)
            return o.error();
        oriented.push_back(std::move(o).value());
    }
    QString list;
    const std::vector<std::string> prefixes = layerSets(options.layers, list);
    std::vector<GridSet> sets;
    for (std::size_t i = 0; i < oriented.size(); ++i)
        sets.push_back({prefixes[i], &oriented[i].grid()});
    Result<void> r = writeFogSets(sets, path, m_exact, interrupter, {{QLatin1String(LayersKey), list}});
    if (!r)
        return r.error();
    return WriteReport{{path}, {}, {}};
}

Result<void> VdbFormat::writeSets(const std::vector<GridSet> &sets, const QString &path, Interrupter &interrupter) const
{
    const InterrupterScope scope(interrupter, "Writing OpenVDB file");
    if (sets.empty())
        return makeError(Error::Kind::Input, QStringLiteral("cannot write %1: no grids").arg(path));
    return writeFogSets(sets, path, m_exact, interrupter);
}

std::vector<std::string> VdbFormat::layerSets(const std::vector<WriteLayer> &layers, QString &list)
{
    std::vector<std::string> out;
    QJsonArray entries;
    QSet<QString> taken;
    for (std::size_t i = 0; i < layers.size(); ++i) {
        const WriteLayer &l = layers[i];
        QString prefix;
        if (i > 0) {
            const QString base = l.name.isEmpty() ? QStringLiteral("layer") : l.name;
            prefix = base + QLatin1Char('/');
            for (int n = 2; taken.contains(prefix); ++n)
                prefix = QStringLiteral("%1 %2/").arg(base).arg(n);
        }
        taken.insert(prefix);
        out.push_back(prefix.toStdString());
        QJsonObject entry{{QStringLiteral("name"), l.name}, {QStringLiteral("grid"), prefix}, {QStringLiteral("visible"), l.visible},
                          {QStringLiteral("locked"), l.locked}};
        if (!l.source.isEmpty())
            entry[QStringLiteral("source")] = l.source;
        entries.append(entry);
    }
    list = QString::fromUtf8(QJsonDocument(entries).toJson(QJsonDocument::Compact));
    return out;
}

std::vector<VdbFormat::LayerEntry> VdbFormat::layerList(const QMap<QString, QString> &metadata)
{
    std::vector<LayerEntry> out;
    const QJsonArray layers = QJsonDocument::fromJson(metadata.value(QLatin1String(LayersKey)).toUtf8()).array();
    for (const QJsonValue &v : layers) {
        const QJsonObject o = v.toObject();
        out.push_back({o.value(QStringLiteral("name")).toString(), o.value(QStringLiteral("grid")).toString(), o.value(QStringLiteral("source")).toString(),
                       o.value(QStringLiteral("visible")).toBool(true), o.value(QStringLiteral("locked")).toBool(false)});
    }
    // The first is the file's own set; a list that says otherwise is not ours to follow.
    if (!out.empty() && !out.front().prefix.isEmpty())
        out.clear();
    return out;
}

namespace {

/// The file's first grid set: in the .vdb helper where there is one (this process need not
/// load OpenVDB), else in OpenVDB here.
Result<VoxelGrid> readFirstSet(const QString &path, const QString &helper, Interrupter &interrupter)
{
    if (!helper.isEmpty())
        return vdbhelper::read(helper, path, QString(), interrupter);
    const Result<VdbFormat::OpenVdb> vdb = VdbFormat::openVdb();
    if (!vdb)
        return makeError(vdb.error().kind, QStringLiteral("cannot read %1: %2").arg(path, vdb.error().message));
    return vdb->read(path, interrupter);
}

} // namespace

Result<std::vector<ReadLayer>> VdbFormat::readLayers(const QString &path, Interrupter &interrupter)
{
    const QString helper = vdbhelper::helper();
    Result<VoxelGrid> first = readFirstSet(path, helper, interrupter);
    if (!first)
        return first.error();
    const std::vector<LayerEntry> list = layerList(first->metadata());
    std::vector<ReadLayer> out;
    if (list.size() < 2) {
        out.push_back({list.empty() ? QFileInfo(path).completeBaseName() : list.front().name, list.empty() || list.front().visible, std::move(first).value(),
                       !list.empty() && list.front().locked, list.empty() ? QString() : list.front().source});
        return out;
    }
    if (helper.isEmpty())
        return makeError(Error::Kind::Unsupported, QStringLiteral("cannot read %1: its layers are read by voxsmith-vdb-helper, which is not installed").arg(path));
    Result<std::vector<VoxelGrid>> more = readLayerSets(path, first->spec(), list, [&](const QString &grid) {
        return vdbhelper::read(helper, path, grid, interrupter);
    });
    if (!more)
        return more.error();
    out.push_back({list.front().name, list.front().visible, std::move(first).value(), list.front().locked, list.front().source});
    for (std::size_t k = 1; k < list.size(); ++k)
        out.push_back({list[k].name, list[k].visible, std::move(more.value()[k - 1]), list[k].locked, list[k].source});
    return out;
}

Result<std::vector<VoxelGrid>> VdbFormat::readLayerSets(const QString &path, const GridSpec &first, const std::vector<LayerEntry> &list,
                                                        const std::function<Result<VoxelGrid>(const QString &)> &read)
{
    std::vector<VoxelGrid> out;
    for (std::size_t k = 1; k < list.size(); ++k) {
        Result<VoxelGrid> g = read(list[k].prefix + QStringLiteral("density"));
        if (!g)
            return g.error();
        if (g->spec().dims != first.dims || g->spec().origin != first.origin || g->spec().voxelSize != first.voxelSize)
            return makeError(Error::Kind::Input, QStringLiteral("cannot open %1: its layer \u201c%2\u201d does not lie on the same voxels as the first")
                                                     .arg(QFileInfo(path).fileName(), list[k].name));
        g->metadata().clear(); // the file's, which the first layer keeps
        out.push_back(std::move(g).value());
    }
    return out;
}

Result<VoxelGrid> VdbFormat::read(const QString &path, Interrupter &interrupter)
{
    Result<std::vector<ReadLayer>> layers = readLayers(path, interrupter);
    if (!layers)
        return layers.error();
    if (layers->size() == 1)
        return std::move(layers->front().grid);
    // A Voxsmith document of several layers: what it shows (the file's first grid set is its
    // bottom layer only).
    return visibleLayersMerged(layers.value());
}

VOXSMITH_REGISTER_FORMAT(VdbFormat, 10)

} // namespace voxsmith
