#include "formats/nanovdbformat.h"

#include "grid/colour.h"

#include <nanovdb/util/GridBuilder.h>
#include <nanovdb/util/IO.h>

#include <array>
#include <cstring>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <streambuf>

namespace voxsmith {

namespace {

/// @brief A stream buffer over the output file: NanoVDB's writer writes each grid after room
/// for the segment's header, then seeks back to write the header and forward again. (It
/// went into a string stream made as big as the file, then copied out: twice the file's
/// size beside the grids, 1 GB for the bunny at 1024.)
class DeviceBuffer final : public std::streambuf
{
public:
    explicit DeviceBuffer(QIODevice &device) : m_device(device) { setp(m_buffer.data(), m_buffer.data() + m_buffer.size()); }

protected:
    int_type overflow(int_type c) override
    {
        flush();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char *s, std::streamsize n) override
    {
        if (n > epptr() - pptr()) { // big writes (a grid) go straight to the file
            flush();
            writeAll(m_device, s, std::size_t(n));
            return n;
        }
        std::memcpy(pptr(), s, std::size_t(n));
        pbump(int(n));
        return n;
    }
    int sync() override
    {
        flush();
        return 0;
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        flush();
        const qint64 base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? m_device.pos() : m_device.size();
        if (base + off < 0 || !m_device.seek(base + off))
            return pos_type(off_type(-1));
        return pos_type(off_type(base + off));
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override { return seekoff(off_type(pos), std::ios_base::beg, which); }

private:
    void flush()
    {
        if (pptr() > pbase())
            writeAll(m_device, pbase(), std::size_t(pptr() - pbase()));
        setp(m_buffer.data(), m_buffer.data() + m_buffer.size());
    }

    QIODevice &m_device;
    std::array<char, 1 << 16> m_buffer{};
};

} // namespace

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
            DeviceBuffer buffer(file);
            std::ostream out(&buffer);
            out.exceptions(std::ios_base::badbit); // what writeAll() throws comes through
            nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(out, handles);
            out.flush();
            if (!out)
                throw std::runtime_error("NanoVDB could not write the grids");
        });
        if (!r)
            return r.error();
        return WriteReport{{path}, {}, {}};
    }();
}

VOXSMITH_REGISTER_FORMAT(NanoVdbFormat, 50)

} // namespace voxsmith
