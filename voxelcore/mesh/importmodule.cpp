#include "mesh/importmodule.h"

#include "mesh/importhelper.h"
#include "moduleloader.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>


#include <cstring>
#include <mutex>

namespace voxsmith::importmodule {

namespace {

constexpr const char *FileName = "libvoxsmith-import.so";

struct Module
{
    void (*importMesh)(const QString *, const MeshImporter::Options *, Interrupter *, Result<TriangleMesh> *) = nullptr;
    void (*extensions)(QStringList *) = nullptr;
    bool (*imageFile)(const QString *, std::uint64_t *, Texture *, QString *) = nullptr;
    bool (*imageData)(const QByteArray *, const QString *, std::uint64_t *, Texture *, QString *) = nullptr;
    QString error;
};

const Module &module()
{
    static Module m;
    static std::once_flag once;
    std::call_once(once, [] {
        const Result<void *> loaded = loadModule(FileName, "voxsmith_import_version", QStringLiteral("the import module (assimp, image decoding)"));
        if (!loaded) {
            m.error = loaded.error().message;
            return;
        }
        void *handle = loaded.value();
        Module found;
        if (!resolve(handle, "voxsmith_import_mesh", found.importMesh) || !resolve(handle, "voxsmith_import_extensions", found.extensions)
            || !resolve(handle, "voxsmith_import_image_file", found.imageFile)
            || !resolve(handle, "voxsmith_import_image_data", found.imageData)) {
            m.error = QStringLiteral("the import module lacks an entry point");
            return;
        }
        m = found;
    });
    return m;
}

} // namespace

Result<TriangleMesh> loadMesh(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter)
{
    // assimp runs in the helper process where there is one (the helper itself calls
    // loadInProcess()); in this process otherwise, or when $VOXSMITH_IMPORT_IN_PROCESS is set.
    static const QString helper = qEnvironmentVariableIsSet("VOXSMITH_IMPORT_IN_PROCESS")
        ? QString() : findModuleFile(importhelper::FileName);
    if (!helper.isEmpty())
        return importhelper::load(helper, path, options, interrupter);
    return loadInProcess(path, options, interrupter);
}

Result<TriangleMesh> loadInProcess(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter)
{
    const Module &m = module();
    if (!m.importMesh)
        return makeError(Error::Kind::Unsupported, QStringLiteral("cannot read %1: %2").arg(path, m.error));
    Result<TriangleMesh> out = makeError(Error::Kind::Internal, QStringLiteral("the import module returned nothing"));
    m.importMesh(&path, &options, &interrupter, &out);
    return out;
}

QStringList meshExtensions()
{
    const Module &m = module();
    QStringList out;
    if (m.extensions)
        m.extensions(&out);
    return out;
}

namespace {

/// An image through one of the module's decoders (@p decode calls it, if @p available), or
/// the error either says.
template<typename F>
Result<Texture> decodeImage(bool available, const F &decode)
{
    if (!available)
        return makeError(Error::Kind::Unsupported, module().error);
    Texture t;
    QString why;
    if (!decode(t, why) || t.isNull())
        return makeError(Error::Kind::Input, why.isEmpty() ? QStringLiteral("it could not be decoded") : why);
    return t;
}

} // namespace

Result<Texture> loadImage(const QString &path, std::uint64_t &budgetLeft)
{
    const Module &m = module();
    return decodeImage(m.imageFile != nullptr, [&](Texture &t, QString &why) { return m.imageFile(&path, &budgetLeft, &t, &why); });
}

Result<Texture> loadImageData(const QByteArray &data, const QString &source, std::uint64_t &budgetLeft)
{
    const Module &m = module();
    return decodeImage(m.imageData != nullptr, [&](Texture &t, QString &why) { return m.imageData(&data, &source, &budgetLeft, &t, &why); });
}

} // namespace voxsmith::importmodule
