#include "views/cellgrid.h"

#include "document/editops.h"
#include "grid/colour.h"
#include "views/facebuffer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace voxsmith {

namespace {

bool before(const VoxelBlock *a, const VoxelBlock *b)
{
    const glm::ivec3 &p = a->origin(), &q = b->origin();
    return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
}

glm::ivec3 shifted(const glm::ivec3 &p, int shift) { return {p.x >> shift, p.y >> shift, p.z >> shift}; } // floor, negatives too

/// The cells block at @p origin (in cells) from @p sources, the grid's blocks under it in
/// (x, y, z) order: each cell takes the first voxel with a face that reaches it.
std::unique_ptr<VoxelBlock> cellsOf(const VoxelGrid &grid, const glm::ivec3 &origin, int shift, const std::vector<const VoxelBlock *> &sources)
{
    VoxelBlock::Mask mask{};
    thread_local std::array<VoxelAttributes, VoxelBlock::Size> dense;
    int filled = 0;
    for (const VoxelBlock *src : sources) {
        const VoxelBlock::Mask exposed = FaceBuffer::exposedVoxels(grid, *src);
        for (int w = 0; w < VoxelBlock::Size / 64; ++w)
            for (std::uint64_t bits = exposed[std::size_t(w)]; bits; bits &= bits - 1) {
                const int off = w * 64 + std::countr_zero(bits);
                const int c = VoxelBlock::offsetOf(shifted(src->origin() + VoxelBlock::localOf(off), shift) - origin);
                std::uint64_t &word = mask[std::size_t(c >> 6)];
                if ((word >> (c & 63)) & 1u)
                    continue;
                word |= std::uint64_t(1) << (c & 63);
                VoxelAttributes a;
                a.samples = 1;
                a.colour = unpackRgba8(FaceBuffer::colourOf(grid, *src->find(off)) | 0xff000000u);
                dense[std::size_t(c)] = a;
                ++filled;
            }
    }
    if (!filled)
        return nullptr;
    auto block = std::make_unique<VoxelBlock>(origin);
    block->assign(mask, dense.data());
    return block;
}

} // namespace

CellGrid::CellGrid(const VoxelGrid &grid, int scale, Interrupter *interrupter) : m_shift(std::countr_zero(unsigned(std::max(1, scale))))
{
    rebuild(grid, interrupter);
}

int CellGrid::scaleFor(const VoxelGrid &grid, std::uint64_t budget)
{
    const std::uint64_t shown = FaceBuffer::exposedEstimate(grid);
    int scale = 1;
    while (shown / (std::uint64_t(scale) * std::uint64_t(scale)) > budget)
        scale *= 2;
    return scale;
}

void CellGrid::rebuild(const VoxelGrid &grid, Interrupter *interrupter)
{
    GridSpec spec = grid.spec();
    spec.dims = (spec.dims + scale() - 1) / scale();
    m_cells = VoxelGrid(spec);
    m_cells.setHasColour(grid.hasColour());
    // The grid's blocks by the cells block they fall in, each group in (x, y, z) order.
    std::unordered_map<std::uint64_t, std::size_t> index;
    std::vector<std::pair<glm::ivec3, std::vector<const VoxelBlock *>>> groups;
    std::size_t seen = 0;
    for (const auto &b : grid.blocks()) {
        // (0.2 s for the bunny's 0.9M blocks at 4096: Cancel is looked at on the way)
        if (interrupter && ++seen % 4096 == 0 && interrupter->wasInterrupted(0))
            return;
        const glm::ivec3 origin = VoxelBlock::originOf(shifted(b->origin(), m_shift));
        const auto [it, added] = index.emplace(edit::key(origin / 8), groups.size());
        if (added)
            groups.push_back({origin, {}});
        groups[it->second].second.push_back(b.get());
    }
    std::vector<std::unique_ptr<VoxelBlock>> built(groups.size());
    std::atomic<std::size_t> done{0};
    std::atomic<bool> stop{false};
    tbb::parallel_for(std::size_t(0), groups.size(), [&](std::size_t i) {
        if (stop.load(std::memory_order_relaxed))
            return;
        if (interrupter && (++done % 64) == 0 && interrupter->wasInterrupted(int(100 * done / groups.size())))
            stop = true;
        std::sort(groups[i].second.begin(), groups[i].second.end(), before);
        built[i] = cellsOf(grid, groups[i].first, m_shift, groups[i].second);
    });
    for (auto &b : built)
        if (b)
            m_cells.insertBlock(std::move(b));
    m_cells.sortBlocks();
}

std::unique_ptr<VoxelBlock> CellGrid::buildBlock(const VoxelGrid &grid, const glm::ivec3 &origin) const
{
    // The grid's blocks under these cells: looked up one by one where there are few places
    // (a cell up to 16 voxels wide), else picked from the grid's blocks.
    const glm::ivec3 lo = origin * scale(), hi = lo + VoxelBlock::Dim * scale() - 1;
    const int across = scale(); // the grid's blocks along each axis of a cells block
    std::vector<const VoxelBlock *> sources;
    if (std::uint64_t(across) * std::uint64_t(across) * std::uint64_t(across) <= 4 * std::uint64_t(grid.blockCount()) + 4096) {
        for (int x = lo.x; x <= hi.x; x += VoxelBlock::Dim)
            for (int y = lo.y; y <= hi.y; y += VoxelBlock::Dim)
                for (int z = lo.z; z <= hi.z; z += VoxelBlock::Dim)
                    if (const VoxelBlock *b = grid.findBlock({x, y, z}))
                        sources.push_back(b);
    } else {
        for (const auto &b : grid.blocks())
            if (glm::all(glm::greaterThanEqual(b->origin(), lo)) && glm::all(glm::lessThanEqual(b->origin(), hi)))
                sources.push_back(b.get());
        std::sort(sources.begin(), sources.end(), before);
    }
    return cellsOf(grid, origin, m_shift, sources);
}

std::optional<std::pair<glm::ivec3, glm::ivec3>> CellGrid::update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    if (glm::any(glm::greaterThan(lo, hi)))
        return std::nullopt;
    // A voxel's faces change with its neighbours: the ring around the edit counts too.
    const glm::ivec3 clo = shifted(lo - 1, m_shift), chi = shifted(hi + 1, m_shift);
    const glm::ivec3 blo = VoxelBlock::originOf(clo), bhi = VoxelBlock::originOf(chi);
    const glm::i64vec3 n = glm::i64vec3((bhi - blo) / VoxelBlock::Dim) + std::int64_t(1);
    if (std::uint64_t(n.x * n.y * n.z) > 2 * std::uint64_t(m_cells.blockCount()) + 64) {
        rebuild(grid); // an edit over most of the grid
        return std::pair{clo, chi};
    }
    std::vector<glm::ivec3> origins;
    for (int x = blo.x; x <= bhi.x; x += VoxelBlock::Dim)
        for (int y = blo.y; y <= bhi.y; y += VoxelBlock::Dim)
            for (int z = blo.z; z <= bhi.z; z += VoxelBlock::Dim)
                origins.push_back({x, y, z});
    std::vector<std::unique_ptr<VoxelBlock>> built(origins.size());
    auto build = [&](std::size_t i) { built[i] = buildBlock(grid, origins[i]); };
    if (origins.size() < 8) {
        for (std::size_t i = 0; i < origins.size(); ++i)
            build(i);
    } else {
        tbb::parallel_for(std::size_t(0), origins.size(), build);
    }
    for (std::size_t i = 0; i < origins.size(); ++i)
        m_cells.exchangeBlock(origins[i], std::move(built[i]));
    return std::pair{clo, chi};
}

} // namespace voxsmith
