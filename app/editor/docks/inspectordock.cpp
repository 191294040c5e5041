#include "docks/inspectordock.h"

#include <QFormLayout>
#include <QLabel>

namespace voxsmith {

InspectorDock::InspectorDock(Document *document, QWidget *parent)
    : QDockWidget(tr("Inspector"), parent), m_document(document)
{
    setObjectName(QStringLiteral("InspectorDock"));
    auto *w = new QWidget(this);
    auto *form = new QFormLayout(w);
    auto make = [&](const char *name) {
        auto *l = new QLabel(w);
        l->setObjectName(QString::fromLatin1(name));
        l->setTextInteractionFlags(Qt::TextSelectableByMouse);
        // Text that changes with the mouse must not change the dock's size: that would lay
        // out the window again, and redraw the 3D view, at every hovered voxel.
        l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
        return l;
    };
    m_title = make("title");
    m_index = make("index");
    m_world = make("world");
    m_state = make("state");
    m_swatch = make("swatch");
    m_swatch->setFixedSize(48, 20);
    m_swatch->setAutoFillBackground(true);
    m_rgba = make("rgba");
    m_normal = make("normal");
    m_samples = make("samples");
    form->addRow(m_title);
    form->addRow(tr("Index (i, j, k)"), m_index);
    form->addRow(tr("World position"), m_world);
    form->addRow(tr("State"), m_state);
    form->addRow(tr("Colour"), m_swatch);
    form->addRow(tr("RGBA"), m_rgba);
    form->addRow(tr("Normal"), m_normal);
    form->addRow(tr("Samples merged"), m_samples);
    w->setMinimumWidth(270);
    setWidget(w);
    connect(document, &Document::changed, this, &InspectorDock::refresh);
    refresh();
}

QLabel *InspectorDock::field(const QString &name) const { return widget()->findChild<QLabel *>(name); }

void InspectorDock::setHovered(glm::ivec3 voxel, bool valid)
{
    m_hovered = valid ? std::optional<glm::ivec3>(voxel) : std::nullopt;
    refresh();
}

void InspectorDock::refresh()
{
    const auto &sel = m_document->selection();
    m_shown = sel ? sel : m_hovered;
    m_title->setText(sel ? tr("<b>Selected voxel</b> (Esc clears)") : (m_hovered ? tr("<b>Voxel under the mouse</b>") : tr("<b>No voxel</b>: point at one")));
    const QString none = QStringLiteral("-");
    if (!m_shown || !m_document->hasGrid()) {
        for (QLabel *l : {m_index, m_world, m_state, m_rgba, m_normal, m_samples})
            l->setText(none);
        m_swatch->setPalette(QPalette());
        return;
    }
    const glm::ivec3 p = *m_shown;
    const VoxelGrid &grid = m_document->grid();
    const glm::dvec3 w = grid.spec().indexToWorld(p);
    m_index->setText(QStringLiteral("%1, %2, %3").arg(p.x).arg(p.y).arg(p.z));
    m_world->setText(QStringLiteral("%1, %2, %3").arg(w.x, 0, 'g', 6).arg(w.y, 0, 'g', 6).arg(w.z, 0, 'g', 6));
    const auto a = grid.voxel(p);
    const std::optional<int> layer = a && m_document->layerCount() > 1 ? m_document->layerAt(p) : std::nullopt;
    m_state->setText(layer ? tr("occupied, in the layer \u201c%1\u201d").arg(m_document->layer(*layer).name) : a ? tr("occupied") : tr("empty"));
    if (!a) {
        for (QLabel *l : {m_rgba, m_normal, m_samples})
            l->setText(none);
        m_swatch->setPalette(QPalette());
        return;
    }
    QPalette pal = m_swatch->palette();
    pal.setColor(QPalette::Window, QColor(a->colour.r, a->colour.g, a->colour.b));
    m_swatch->setPalette(pal);
    m_rgba->setText(grid.hasColour() ? QStringLiteral("%1, %2, %3, %4").arg(a->colour.r).arg(a->colour.g).arg(a->colour.b).arg(a->colour.a)
                                     : tr("not computed"));
    if (grid.hasNormals() && a->normal != VoxelAttributes::NoNormal) {
        const glm::vec3 n = decodeNormal(a->normal);
        m_normal->setText(QStringLiteral("%1, %2, %3").arg(n.x, 0, 'f', 3).arg(n.y, 0, 'f', 3).arg(n.z, 0, 'f', 3));
    } else {
        m_normal->setText(tr("not computed"));
    }
    m_samples->setText(QString::number(a->samples));
}

} // namespace voxsmith
