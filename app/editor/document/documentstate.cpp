// The document's state in a grid's metadata: what File > Save and the recovery copies write
// beside the voxels, and what opening such a file takes back out.
#include "document/document.h"

#include "formats/vdbformat.h"
#include "formats/voxelformat.h"
#include "voxelize/voxelizer.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

namespace voxsmith {

namespace {
const QString DocumentKey = QStringLiteral("voxsmith_document");
const QString NameKey = QStringLiteral("voxsmith_name");
const QString ColourKey = QStringLiteral("voxsmith_colour");
const QString RecentKey = QStringLiteral("voxsmith_recent_colours");
const QString SourcePathKey = QStringLiteral("source_path");
const QString LayersKey = QLatin1String(VdbFormat::LayersKey);
const QString CurrentLayerKey = QStringLiteral("voxsmith_current_layer");
} // namespace

QString packedColourName(Rgba8 c) { return QStringLiteral("#%1").arg(packRgba8(c), 8, 16, QLatin1Char('0')); }

std::optional<Rgba8> parsePackedColourName(const QString &s)
{
    bool ok = false;
    const std::uint32_t w = s.startsWith(QLatin1Char('#')) ? s.mid(1).toUInt(&ok, 16) : 0u;
    return ok && s.size() == 9 ? std::optional<Rgba8>(unpackRgba8(w)) : std::nullopt;
}

DocumentSnapshot Document::snapshot(const EditorState &state) const
{
    DocumentSnapshot out;
    std::vector<WriteLayer> layers;
    for (int i = 0; i < layerCount(); ++i) {
        const Layer &l = m_layers[std::size_t(i)];
        out.grids.push_back(std::make_shared<VoxelGrid>(*l.grid));
        layers.push_back({l.name, l.visible, out.grids.back().get(), l.locked, layerMeshPath(i)});
    }
    QString list;
    out.prefixes = VdbFormat::layerSets(layers, list);
    auto &m = out.metadata();
    m.remove(LayersKey); // (a layer read from a file may carry the file's)
    m.remove(CurrentLayerKey);
    if (layerCount() > 1 || m_layers.front().name != tr("Layer 1") || !m_layers.front().visible || m_layers.front().locked) {
        m[LayersKey] = list;
        m[CurrentLayerKey] = QString::number(m_current);
    }
    m[DocumentKey] = QStringLiteral("1");
    m[NameKey] = displayName();
    if (!m_meshPath.isEmpty())
        m[SourcePathKey] = m_meshPath;
    m[ColourKey] = packedColourName(state.colour());
    setModelUpAxis(*out.grids.front(), m_upAxis);
    QStringList recent;
    for (Rgba8 c : state.recentColours())
        recent << packedColourName(c);
    m[RecentKey] = recent.join(QLatin1Char(','));
    return out;
}

Result<void> DocumentSnapshot::write(const QString &path, Interrupter &interrupter) const
{
    VdbFormat format;
    format.setExactAttributes(true);
    std::vector<VdbFormat::GridSet> sets;
    for (std::size_t i = 0; i < grids.size(); ++i)
        sets.push_back({prefixes[i], grids[i].get()});
    return format.writeSets(sets, path, interrupter);
}

int currentLayerOf(const QMap<QString, QString> &metadata) { return metadata.value(CurrentLayerKey).toInt(); }

void Document::restoreState(VoxelGrid &grid, EditorState &state, const VoxelizeOptions &base)
{
    auto &m = grid.metadata();
    QList<Rgba8> recent;
    for (const QString &name : m.value(RecentKey).split(QLatin1Char(','), Qt::SkipEmptyParts))
        if (auto c = parsePackedColourName(name))
            recent << *c;
    // setColour() puts a colour first among the recent ones: oldest first, current last.
    for (auto it = recent.crbegin(); it != recent.crend(); ++it)
        state.setColour(*it);
    if (auto c = parsePackedColourName(m.value(ColourKey)))
        state.setColour(*c);
    // The settings it was voxelized with, for Voxelize Again.
    m_options = optionsFromMetadata(m, base);
    m_options.colour = grid.hasColour();
    m_options.normals = grid.hasNormals();
    setOrigin(m.value(SourcePathKey));
    for (auto it = m.begin(); it != m.end();)
        it = it.key().startsWith(QLatin1String("voxsmith_")) ? m.erase(it) : std::next(it);
}

} // namespace voxsmith
