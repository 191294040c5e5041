// Extrude: in 3D, press on a face and drag along it, as Goxel's and MagicaVoxel's face tools do.
// The face is the flat region of open faces joined to the one under the mouse (within the
// selection when there is one); dragging out adds layers of it, each voxel in its face's
// colour, over empty cells only; dragging in takes layers away. The layers follow the mouse
// while the button is down and are one undo step.
#include "edittool.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <unordered_map>

namespace voxsmith {

namespace {
class Extrude : public EditTool
{
public:
    using EditTool::EditTool;

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override { return e.hitsVoxel() ? std::optional<glm::ivec3>(e.hit->voxel) : std::nullopt; }

    void press(const ToolEvent &e) override
    {
        Document *d = document();
        if (e.inSlice() || !e.hitsVoxel() || !e.rayAt || !d->hasGrid())
            return;
        const glm::ivec3 n = e.hit->normal;
        const int side = n.z ? (n.z < 0 ? 0 : 1) : n.y ? (n.y < 0 ? 2 : 3) : (n.x < 0 ? 4 : 5);
        m_face.clear();
        for (const glm::ivec3 &p : edit::faceRegion(d->grid(), e.hit->voxel, side, d->selectedCells()))
            m_face.emplace_back(p, *d->grid().voxel(p));
        if (m_face.empty())
            return;
        m_normal = n;
        m_anchor = glm::dvec3(e.hit->voxel) + 0.5 + 0.5 * glm::dvec3(n); // the middle of the face clicked
        m_start = along(e, e.pos).value_or(0.0);
        m_layers = 0;
        m_original.clear();
        d->beginStroke();
        setBusy(true);
    }

    void move(const ToolEvent &e) override
    {
        if (!isBusy())
            return;
        if (const std::optional<double> s = along(e, e.pos))
            setLayers(int(std::lround(*s - m_start)));
    }

    void release(const ToolEvent &e) override
    {
        if (!isBusy())
            return;
        move(e);
        finish();
    }

    void cancel() override
    {
        if (!isBusy())
            return;
        setLayers(0); // back to how it was (the stroke then holds no change)
        finish();
    }

private:
    /// Where the mouse at @p pos is along the line through the face's middle along its
    /// normal, in voxels from the middle; nothing when the ray runs along the line.
    std::optional<double> along(const ToolEvent &e, QPointF pos) const
    {
        const std::optional<edit::Ray> ray = e.rayAt(pos);
        if (!ray)
            return std::nullopt;
        const glm::dvec3 n(m_normal), d = glm::normalize(ray->dir), w = ray->origin - m_anchor;
        const double b = glm::dot(d, n), denominator = 1.0 - b * b;
        if (denominator < 1e-3)
            return std::nullopt;
        return (glm::dot(w, n) - glm::dot(w, d) * b) / denominator;
    }

    /// Puts the face out by @p layers (in, where negative): the cells of the layers between
    /// the last count and this one get their state for it.
    void setLayers(int layers)
    {
        if (layers == m_layers)
            return;
        const VoxelGrid &grid = document()->grid();
        std::vector<std::pair<glm::ivec3, std::optional<VoxelAttributes>>> changes;
        const int lo = std::min(layers, m_layers), hi = std::max(layers, m_layers);
        for (int i = lo; i <= hi; ++i) {
            if (i == 0)
                continue;
            // Layer i > 0 lies i cells out from the face; layer i < 0 is the face's own layer
            // (-1) and those behind it.
            const int step = i > 0 ? i : i + 1;
            const bool wanted = i > 0 ? i <= layers : i >= layers;
            const bool had = i > 0 ? i <= m_layers : i >= m_layers;
            if (wanted == had)
                continue;
            for (const auto &[p, a] : m_face) {
                const glm::ivec3 c = p + m_normal * step;
                if (!grid.spec().contains(c))
                    continue;
                const std::uint64_t k = edit::key(c);
                auto it = m_original.find(k);
                if (it == m_original.end())
                    it = m_original.emplace(k, grid.voxel(c)).first;
                const std::optional<VoxelAttributes> &original = it->second;
                std::optional<VoxelAttributes> to = original;
                if (wanted)
                    to = i > 0 ? (original ? original : std::optional<VoxelAttributes>(a)) : std::nullopt;
                changes.emplace_back(c, to);
            }
        }
        m_layers = layers;
        document()->putVoxels(changes, tr("Extrude"));
    }

    void finish()
    {
        setBusy(false);
        m_face.clear();
        m_original.clear();
        document()->endStroke();
    }

    std::vector<std::pair<glm::ivec3, VoxelAttributes>> m_face; // the face's voxels as they were
    std::unordered_map<std::uint64_t, std::optional<VoxelAttributes>> m_original; // cells touched, before
    glm::ivec3 m_normal{0, 0, 1};
    glm::dvec3 m_anchor{0.0};
    double m_start = 0.0;
    int m_layers = 0;
};
} // namespace

ToolInfo extrudeTool()
{
    return {QStringLiteral("extrude"), QT_TRANSLATE_NOOP("Tools", "E&xtrude"),
            QT_TRANSLATE_NOOP("Tools", "In the 3D view, drag a face out to add layers of it, or in to take layers away"),
            QKeySequence(Qt::Key_X), [](Document *d, EditorState *s) { return std::make_unique<Extrude>(d, s); }};
}

} // namespace voxsmith
