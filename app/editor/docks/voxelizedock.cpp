#include "docks/voxelizedock.h"

#include "grid/gridspec.h"
#include "voxelize/voxelizer.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QIcon>
#include <QPixmap>
#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>
#include <QStandardItemModel>
#include <QVBoxLayout>

#include <glm/geometric.hpp>

#include <cmath>

namespace voxsmith {

namespace {
void setItemEnabled(QComboBox *box, int index, bool enabled, const QString &tooltip)
{
    auto *model = qobject_cast<QStandardItemModel *>(box->model());
    if (!model)
        return;
    QStandardItem *item = model->item(index);
    item->setEnabled(enabled);
    item->setToolTip(tooltip);
    if (!enabled && box->currentIndex() == index)
        box->setCurrentIndex(0);
}
} // namespace

VoxelizeDock::VoxelizeDock(Document *document, QWidget *parent)
    : QDockWidget(tr("Voxelize"), parent), m_document(document)
{
    setObjectName(QStringLiteral("VoxelizeDock"));
    auto *w = new QWidget(this);
    auto *form = new QFormLayout;
    createGridFields(w);
    createFillFields(w);
    createColourFields(w);
    m_button = new QPushButton(tr("Voxelize"), w);
    m_button->setDefault(true);
    form->addRow(tr("Resolution"), m_resolution);
    form->addRow(QString(), m_preview);
    form->addRow(tr("Backend"), m_backend);
    form->addRow(tr("Raster"), m_raster);
    form->addRow(tr("Voxels"), m_voxels);
    form->addRow(tr("Fill"), m_fill);
    form->addRow(tr("Inside"), m_inside);
    form->addRow(tr("Interior"), m_interior);
    form->addRow(QString(), m_colour);
    form->addRow(tr("Colours"), m_colourMode);
    form->addRow(QString(), m_normals);
    auto *layout = new QVBoxLayout(w);
    layout->addLayout(form);
    layout->addWidget(m_button);
    m_note = new QLabel(w);
    m_note->setObjectName(QStringLiteral("VoxelizeNote"));
    m_note->setWordWrap(true);
    m_note->setForegroundRole(QPalette::PlaceholderText);
    m_note->hide();
    layout->addWidget(m_note);
    layout->addStretch(1);
    setWidget(w);
    connectFields();
    updatePreview();
    updateRaster();
    updateFill();
}

void VoxelizeDock::createGridFields(QWidget *w)
{
    m_resolution = new QSpinBox(w);
    m_resolution->setRange(VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution);
    m_resolution->setValue(256);
    m_resolution->setToolTip(tr("Voxels along the longest side of the mesh's bounding box"));
    m_preview = new QLabel(w);
    m_preview->setWordWrap(true);
    m_backend = new QComboBox(w);
    m_backend->addItem(tr("Automatic"), int(Backend::Auto));
    m_backend->addItem(tr("CPU (exact reference)"), int(Backend::Cpu));
    m_backend->addItem(tr("GPU"), int(Backend::Gpu));
    m_raster = new QComboBox(w);
    m_raster->addItem(tr("Best available"), int(RasterMode::Best));
    m_raster->addItem(tr("Hardware (conservative)"), int(RasterMode::Hardware));
    m_raster->addItem(tr("Software (conservative)"), int(RasterMode::Software));
    m_raster->addItem(tr("None (plain, leaves holes)"), int(RasterMode::None));
    m_raster->setToolTip(tr("How the GPU finds the voxels a triangle covers"));
    m_voxels = new QComboBox(w);
    m_voxels->addItem(tr("Conservative: every voxel touched"), int(VoxelMode::Conservative));
    m_voxels->addItem(tr("Thin: fewest voxels without gaps"), int(VoxelMode::Thin));
}

void VoxelizeDock::createFillFields(QWidget *w)
{
    m_fill = new QComboBox(w);
    m_fill->addItem(tr("Surface"), int(FillMode::Surface));
    m_fill->addItem(tr("Solid"), int(FillMode::Solid));
    m_fill->setItemData(0, tr("Only the voxels the surface touches"), Qt::ToolTipRole);
    m_fill->setItemData(1, tr("The surface and every voxel inside it; the interior is stored as 8 x 8 x 8 tiles"), Qt::ToolTipRole);
    m_inside = new QComboBox(w);
    m_inside->addItem(tr("Automatic"), int(InsideMethod::Auto));
    m_inside->addItem(tr("Winding number"), int(InsideMethod::Winding));
    m_inside->addItem(tr("Ray parity"), int(InsideMethod::Parity));
    m_inside->addItem(tr("Flood from outside"), int(InsideMethod::Flood));
    m_inside->setItemData(0, tr("The exact test for the mesh: winding number for a closed, consistently oriented mesh, "
                                "ray parity where faces are flipped, winding number per tile where it has holes"), Qt::ToolTipRole);
    m_inside->setItemData(1, tr("Generalized winding number: handles holes, gaps and overlapping parts; needs consistently oriented faces"), Qt::ToolTipRole);
    m_inside->setItemData(2, tr("Counts surface crossings along rays: any orientation, but the overlap of two closed parts is left empty"), Qt::ToolTipRole);
    m_inside->setItemData(3, tr("Everything the outside cannot reach: ignores orientation, but leaks through any hole"), Qt::ToolTipRole);
    m_interior = new QComboBox(w);
    m_interior->addItem(tr("Mean of the surface"));
    m_interior->addItem(tr("Choose..."));
    m_interior->setToolTip(tr("The colour of the voxels inside"));
}

void VoxelizeDock::createColourFields(QWidget *w)
{
    m_colour = new QCheckBox(tr("Colour"), w);
    m_colour->setChecked(true);
    m_colourMode = new QComboBox(w);
    m_colourMode->addItem(tr("Mean of the surface"), int(ColourMode::Mean));
    m_colourMode->addItem(tr("Largest area"), int(ColourMode::Dominant));
    m_colourMode->setItemData(0, tr("Each voxel's colour is the area-weighted mean of the surface in it"), Qt::ToolTipRole);
    m_colourMode->setItemData(1, tr("Each voxel takes the colour covering most of its surface: no new colours, good for palettes "
                                    "(computed on the CPU)"), Qt::ToolTipRole);
    m_normals = new QCheckBox(tr("Normals"), w);
}

void VoxelizeDock::connectFields()
{
    connect(m_resolution, &QSpinBox::valueChanged, this, &VoxelizeDock::updatePreview);
    connect(m_colour, &QCheckBox::toggled, this, &VoxelizeDock::updatePreview);
    connect(m_colour, &QCheckBox::toggled, m_colourMode, &QWidget::setEnabled);
    connect(m_normals, &QCheckBox::toggled, this, &VoxelizeDock::updatePreview);
    connect(m_voxels, &QComboBox::currentIndexChanged, this, &VoxelizeDock::updatePreview);
    connect(m_backend, &QComboBox::currentIndexChanged, this, &VoxelizeDock::updateRaster);
    connect(m_voxels, &QComboBox::currentIndexChanged, this, &VoxelizeDock::updateRaster);
    connect(m_button, &QPushButton::clicked, this, &VoxelizeDock::voxelizeRequested);
    connect(m_fill, &QComboBox::currentIndexChanged, this, &VoxelizeDock::updateFill);
    connect(m_fill, &QComboBox::currentIndexChanged, this, &VoxelizeDock::updatePreview);
    connect(m_interior, &QComboBox::activated, this, [this](int index) {
        if (index == 1)
            chooseInteriorColour();
        else
            setInteriorColour(std::nullopt);
    });
    connect(m_document, &Document::changed, this, [this](Document::Change c) {
        if (c == Document::Change::Mesh)
            m_area = -1.0; // measured again for the new mesh, once
        if (c == Document::Change::Mesh || c == Document::Change::Grid)
            updatePreview();
    });
}

void VoxelizeDock::updateFill()
{
    const bool solid = FillMode(m_fill->currentData().toInt()) == FillMode::Solid;
    m_inside->setEnabled(solid);
    m_interior->setEnabled(solid);
    m_voxels->setEnabled(!solid);
    m_voxels->setToolTip(solid ? tr("A solid starts from the conservative surface: every voxel the surface touches")
                               : tr("Which voxels count as touched by the surface"));
}

void VoxelizeDock::setInteriorColour(std::optional<Rgba8> colour)
{
    m_interiorColour = colour;
    if (m_interior->count() > 2)
        m_interior->removeItem(2);
    if (colour) {
        QPixmap swatch(16, 16);
        swatch.fill(QColor(colour->r, colour->g, colour->b));
        m_interior->addItem(QIcon(swatch), QColor(colour->r, colour->g, colour->b).name());
        m_interior->setCurrentIndex(2);
    } else {
        m_interior->setCurrentIndex(0);
    }
}

void VoxelizeDock::chooseInteriorColour()
{
    const Rgba8 start = m_interiorColour.value_or(Rgba8{200, 200, 200, 255});
    const QColor c = QColorDialog::getColor(QColor(start.r, start.g, start.b), this, tr("Interior Colour"));
    if (c.isValid())
        setInteriorColour(Rgba8{std::uint8_t(c.red()), std::uint8_t(c.green()), std::uint8_t(c.blue()), 255});
    else
        setInteriorColour(m_interiorColour); // back to what it was
}

VoxelizeOptions VoxelizeDock::options() const
{
    VoxelizeOptions o;
    o.resolution = m_resolution->value();
    o.backend = Backend(m_backend->currentData().toInt());
    o.raster = RasterMode(m_raster->currentData().toInt());
    o.voxels = VoxelMode(m_voxels->currentData().toInt());
    o.fill = FillMode(m_fill->currentData().toInt());
    o.inside = InsideMethod(m_inside->currentData().toInt());
    o.fillColour = m_interiorColour;
    o.colour = m_colour->isChecked();
    o.colourMode = ColourMode(m_colourMode->currentData().toInt());
    o.normals = m_normals->isChecked();
    return o;
}

void VoxelizeDock::setOptions(const VoxelizeOptions &o)
{
    m_resolution->setValue(o.resolution);
    auto pick = [](QComboBox *box, int v) {
        const int i = box->findData(v);
        if (i >= 0 && box->model()->flags(box->model()->index(i, 0)) & Qt::ItemIsEnabled)
            box->setCurrentIndex(i);
    };
    pick(m_backend, int(o.backend));
    pick(m_raster, int(o.raster));
    pick(m_voxels, int(o.voxels));
    pick(m_fill, int(o.fill));
    pick(m_inside, int(o.inside));
    setInteriorColour(o.fillColour);
    m_colour->setChecked(o.colour);
    pick(m_colourMode, int(o.colourMode));
    m_colourMode->setEnabled(o.colour);
    m_normals->setChecked(o.normals);
}

void VoxelizeDock::setGpu(const GLCapabilities *caps, const QString &unavailableReason)
{
    m_autoUsesGpu = Voxelizer::autoUsesGpu(caps);
    updateRaster();
    if (!caps) {
        const QString why = tr("No OpenGL 4.5 GPU context: %1").arg(unavailableReason);
        setItemEnabled(m_backend, 2, false, why);
        for (int i = 1; i < 4; ++i)
            setItemEnabled(m_raster, i, false, why);
        return;
    }
    setItemEnabled(m_backend, 2, true, tr("Voxelize on %1").arg(caps->renderer));
    setItemEnabled(m_raster, 1, caps->hasHardwareConservativeRaster(),
                   caps->hasHardwareConservativeRaster() ? tr("Conservative rasterization in hardware on %1").arg(caps->renderer)
                                                         : caps->hardwareRasterUnavailableReason());
    setItemEnabled(m_raster, 2, true, tr("Edge shifting in a geometry shader: exact on any GPU"));
    setItemEnabled(m_raster, 3, true, tr("Plain rasterization: shows what conservative raster buys"));
}

void VoxelizeDock::setNote(const QString &text)
{
    m_note->setText(text);
    m_note->setVisible(!text.isEmpty());
}

void VoxelizeDock::updateRaster()
{
    // The raster mode matters only where the GPU voxelizes, and not for thin voxels.
    const Backend b = Backend(m_backend->currentData().toInt());
    const bool gpu = b == Backend::Gpu || (b == Backend::Auto && m_autoUsesGpu);
    const bool thin = VoxelMode(m_voxels->currentData().toInt()) == VoxelMode::Thin;
    m_raster->setEnabled(gpu && !thin);
    m_raster->setToolTip(!gpu ? (b == Backend::Cpu ? tr("The CPU backend computes exactly which voxels a triangle touches; it has no raster mode")
                                                   : tr("Automatic uses the CPU here (no hardware GPU); choose GPU to pick a raster mode"))
                         : thin ? tr("Thin voxels use plain rasterization along all three axes; the raster mode does not apply")
                                : tr("How the GPU finds the voxels a triangle covers"));
}

std::optional<VoxelizeDock::Estimate> VoxelizeDock::estimate() const
{
    const TriangleMesh *mesh = m_document->mesh();
    if (!mesh)
        return std::nullopt;
    const GridSpec spec = GridSpec::fit(mesh->bounds(), m_resolution->value());
    if (m_area < 0.0) {
        m_area = 0.0;
        double volume = 0.0;
        const auto &p = mesh->positions();
        const auto &idx = mesh->indices();
        const glm::dvec3 c = 0.5 * (mesh->bounds().min + mesh->bounds().max);
        for (std::size_t t = 0; t < mesh->triangleCount(); ++t) {
            const glm::dvec3 a = glm::dvec3(p[idx[3 * t]]) - c, b = glm::dvec3(p[idx[3 * t + 1]]) - c, d = glm::dvec3(p[idx[3 * t + 2]]) - c;
            m_area += 0.5 * glm::length(glm::cross(b - a, d - a));
            volume += glm::dot(a, glm::cross(b, d)) / 6.0;
        }
        m_volume = std::abs(volume);
    }
    // Surface voxels per voxel face of surface area, and bytes per voxel (12 for the
    // attributes, the rest the blocks' unused room), measured on the bunny and igea scans at
    // 512 (voxsmith-cli --stats): conservative 1.46 and 14.6 bytes, thin 0.85 and 16.3.
    // Files: about 3 bytes a voxel for density, 3.4 for colour, 11.6 for normals, a third
    // more for thin voxels (less coherent).
    const bool thin = VoxelMode(m_voxels->currentData().toInt()) == VoxelMode::Thin;
    const bool solid = FillMode(m_fill->currentData().toInt()) == FillMode::Solid;
    Estimate e;
    const double surface = std::min(double(spec.voxelCapacity()), (thin && !solid ? 0.85 : 1.46) * m_area / (spec.voxelSize * spec.voxelSize));
    e.voxels = surface;
    e.memoryBytes = e.voxels * (thin ? 16.3 : 14.6);
    e.fileBytes = e.voxels * (3.0 + (m_colour->isChecked() ? 3.4 : 0.0) + (m_normals->isChecked() ? 11.6 : 0.0)) * (thin ? 1.35 : 1.0);
    if (solid) {
        // The interior: mostly 8^3 tiles (about 200 bytes in memory, 30 in a file, each).
        const double interior = std::min(double(spec.voxelCapacity()), m_volume / std::pow(spec.voxelSize, 3.0));
        e.voxels = std::min(double(spec.voxelCapacity()), surface + interior);
        e.memoryBytes += interior / 512.0 * 200.0;
        e.fileBytes += interior / 512.0 * 30.0;
    }
    return e;
}

void VoxelizeDock::updatePreview()
{
    const std::optional<Estimate> e = estimate();
    m_button->setEnabled(bool(e));
    if (!e) {
        m_preview->setText(tr("Open a mesh to voxelize it."));
        return;
    }
    const GridSpec spec = GridSpec::fit(m_document->mesh()->bounds(), m_resolution->value());
    const QLocale locale;
    auto mib = [&](double bytes) { return locale.toString(bytes / (1024.0 * 1024.0), 'f', bytes < 10.0 * 1024 * 1024 ? 1 : 0); };
    m_preview->setText(tr("%1 x %2 x %3 voxels, about %4 occupied: %5 MiB in memory, %6 MiB exported")
                           .arg(spec.dims.x).arg(spec.dims.y).arg(spec.dims.z)
                           .arg(locale.toString(qlonglong(std::llround(e->voxels))), mib(e->memoryBytes), mib(e->fileBytes)));
}

} // namespace voxsmith
