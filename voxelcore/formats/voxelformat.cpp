#include "formats/voxelformat.h"

#include "formats/vdbformat.h"

#include <QFileInfo>

namespace voxsmith {

std::unique_ptr<VoxelGrid> VoxelFormat::read(const QString &, Interrupter &)
{
    setError(QStringLiteral("%1 files cannot be read").arg(name()));
    return nullptr;
}

bool VoxelFormat::write(const VoxelGrid &, const QString &, Interrupter &)
{
    setError(QStringLiteral("%1 files cannot be written").arg(name()));
    return false;
}

QString VoxelFormat::nameFilter() const
{
    QStringList patterns;
    for (const QString &e : extensions())
        patterns << QStringLiteral("*.") + e;
    return QStringLiteral("%1 (%2)").arg(name(), patterns.join(QLatin1Char(' ')));
}

std::vector<std::unique_ptr<VoxelFormat>> FormatRegistry::all()
{
    std::vector<std::unique_ptr<VoxelFormat>> list;
    list.push_back(std::make_unique<VdbFormat>());
    return list;
}

std::unique_ptr<VoxelFormat> FormatRegistry::forPath(const QString &path, VoxelFormat::Capability need)
{
    const QString suffix = QFileInfo(path).suffix().toLower();
    for (auto &f : all())
        if ((f->capabilities() & need) && f->extensions().contains(suffix))
            return std::move(f);
    return nullptr;
}

std::unique_ptr<VoxelFormat> FormatRegistry::forName(const QString &shortName)
{
    for (auto &f : all())
        if (f->shortName() == shortName)
            return std::move(f);
    return nullptr;
}

QStringList FormatRegistry::extensions(VoxelFormat::Capability need)
{
    QStringList out;
    for (const auto &f : all())
        if (f->capabilities() & need)
            out << f->extensions();
    return out;
}

} // namespace voxsmith
