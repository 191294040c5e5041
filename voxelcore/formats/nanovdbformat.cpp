#include "formats/nanovdbformat.h"

#include "grid/colour.h"

#include <nanovdb/util/GridBuilder.h>
#include <nanovdb/util/IO.h>

#include <optional>
#include <sstream>
#include <stdexcept>

namespace voxsmith {

QString NanoVdbFormat::description() const
{
    return QStringLiteral("GPU renderers: the fog volume and colours as NanoVDB grids");
}

Result<WriteReport> NanoVdbFormat::write(const VoxelGrid &source, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing NanoVDB file");
    const Result<OrientedGrid> oriented = OrientedGrid::of(*this, source, options);
    if (!oriented)
        return oriented.error();
    const VoxelGrid &grid = oriented->grid();
    const GridSpec &spec = grid.spec();
    const nanovdb::Vec3d origin(spec.origin.x + 0.5 * spec.voxelSize, spec.origin.y + 0.5 * spec.voxelSize, spec.origin.z + 0.5 * spec.voxelSize);
    return [&]() -> Result<WriteReport> {
        Result<void> r = writeFile(path, [&](QIODevice &file) {
            std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
            {
                nanovdb::GridBuilder<float> builder(0.0f, nanovdb::GridClass::FogVolume);
                auto acc = builder.getAccessor();
                grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { acc.setValue(nanovdb::Coord(v.x, v.y, v.z), 1.0f); });
                if (interrupter.wasInterrupted(40))
                    throw WriteCancelled{};
                handles.push_back(builder.getHandle<>(spec.voxelSize, origin, "density"));
            }
            if (grid.hasColour()) {
                const auto &lut = srgb8ToLinearTable();
                nanovdb::GridBuilder<nanovdb::Vec3f> builder(nanovdb::Vec3f(0.0f), nanovdb::GridClass::Unknown);
                auto acc = builder.getAccessor();
                grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
                    acc.setValue(nanovdb::Coord(v.x, v.y, v.z), nanovdb::Vec3f(lut[a.colour.r], lut[a.colour.g], lut[a.colour.b]));
                });
                if (interrupter.wasInterrupted(80))
                    throw WriteCancelled{};
                handles.push_back(builder.getHandle<>(spec.voxelSize, origin, "Cd"));
            }
            // NanoVDB's stream writer seeks forward past what it has written, which a string
            // stream allows only within its contents: start with room for everything.
            std::size_t room = 1 << 16;
            for (const auto &h : handles)
                room += std::size_t(h.size()) + 1024;
            std::ostringstream out(std::string(room, '\0'), std::ios_base::binary);
            nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(out, handles);
            const std::streamoff end = out.tellp();
            if (!out || end <= 0 || std::size_t(end) > room)
                throw std::runtime_error("NanoVDB could not encode the grids");
            const std::string bytes = out.str();
            writeAll(file, bytes.data(), std::size_t(end));
        });
        if (!r)
            return r.error();
        return WriteReport{{path}, {}, {}};
    }();
}

VOXSMITH_REGISTER_FORMAT(NanoVdbFormat, 50)

} // namespace voxsmith
