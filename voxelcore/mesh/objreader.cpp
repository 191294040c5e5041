// Wavefront OBJ (and its MTL materials), read in parallel chunks. OBJ is the most common input
// and big scans come as OBJ, so it gets a reader of its own: several times faster than assimp,
// correctly rounded numbers (std::from_chars), NaN and infinity read as what they are (and
// their triangles dropped later), polygons triangulated by ear clipping.
#include "counttext.h"
#include "mesh/importmodule.h"
#include "mesh/meshimporter.h"

#include <tbb/parallel_for.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHash>
#include <QSet>
#include <QUtf8StringView>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <charconv>
#include <cmath>
#include <limits>
#include <cstring>
#include <string_view>
#include <unordered_map>

namespace voxsmith {

namespace {

using Sv = std::string_view;

inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

inline Sv trim(Sv s)
{
    while (!s.empty() && (isSpace(s.front()) || s.front() == '\n'))
        s.remove_prefix(1);
    while (!s.empty() && (isSpace(s.back()) || s.back() == '\n'))
        s.remove_suffix(1);
    return s;
}

/// Next whitespace-separated token of @p s, which is advanced past it.
inline Sv token(Sv &s)
{
    std::size_t i = 0;
    while (i < s.size() && isSpace(s[i]))
        ++i;
    std::size_t j = i;
    while (j < s.size() && !isSpace(s[j]))
        ++j;
    const Sv t = s.substr(i, j - i);
    s.remove_prefix(j);
    return t;
}

/// The next line of @p text (without its newline); @p text is advanced past it.
inline Sv nextLine(Sv &text)
{
    const std::size_t nl = text.find('\n');
    const Sv line = text.substr(0, nl);
    text.remove_prefix(nl == Sv::npos ? text.size() : nl + 1);
    return line;
}

/// Skips a UTF-8 byte order mark, which is no part of the first line.
inline void skipByteOrderMark(Sv &text)
{
    if (text.substr(0, 3) == Sv("\xEF\xBB\xBF", 3))
        text.remove_prefix(3);
}

/// For a number std::from_chars found out of range: whether it is too small rather than too
/// large, from its decimal magnitude (the first significant digit's place plus the exponent),
/// so that 0.000...01 with 340 zeros is 0, not infinity, and 1000e-5000 is 0 too.
inline bool isTiny(Sv t)
{
    std::size_t i = (!t.empty() && (t.front() == '-' || t.front() == '+')) ? 1 : 0;
    long long magnitude = 0; // the first significant digit is at 10^(magnitude - 1)
    bool significant = false, point = false;
    for (; i < t.size(); ++i) {
        const char ch = t[i];
        if (ch == '.') {
            point = true;
        } else if (ch >= '0' && ch <= '9') {
            if (!significant && ch != '0')
                significant = true;
            if (significant && !point)
                ++magnitude;
            else if (!significant && point)
                --magnitude;
        } else {
            break;
        }
    }
    long long exponent = 0;
    if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        const char *first = t.data() + i + 1, *last = t.data() + t.size();
        if (first < last && *first == '+')
            ++first;
        if (std::from_chars(first, last, exponent).ec == std::errc::result_out_of_range)
            exponent = (first < last && *first == '-') ? -(1LL << 40) : (1LL << 40);
    }
    return magnitude + exponent < 0;
}

/// Parses a float. Out-of-range values become what they are: +-infinity for too large (so
/// that their triangles are dropped as non-finite), 0 for too small. std::from_chars leaves
/// its output unchanged on overflow, so parse as double and narrow.
inline bool parseFloat(Sv t, float &out)
{
    if (!t.empty() && t.front() == '+')
        t.remove_prefix(1);
    if (t.empty())
        return false;
    double d = 0.0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), d);
    if (r.ec == std::errc::result_out_of_range) {
        const bool negative = t.front() == '-';
        d = isTiny(t) ? (negative ? -0.0 : 0.0) : (negative ? -HUGE_VAL : HUGE_VAL);
    } else if (r.ec != std::errc()) {
        return false;
    }
    out = float(d); // beyond float range: +-inf
    return true;
}

inline bool parseInt(Sv t, long long &out)
{
    if (!t.empty() && t.front() == '+')
        t.remove_prefix(1);
    const auto r = std::from_chars(t.data(), t.data() + t.size(), out);
    return r.ec == std::errc() && r.ptr == t.data() + t.size();
}

/// A face corner. Absolute indices are stored 0-based; relative (negative) ones as an offset
/// from the start of their chunk, made absolute once every chunk's vertex count is known (an
/// offset below zero reaches back into earlier chunks). vt is -1 when absent.
struct RawIndex
{
    std::int32_t v = 0, vt = -1; // 12 bytes a corner: big scans have millions of them
    bool vRelative = false, vtRelative = false;
};

struct Chunk
{
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> colours;   // only for vertices that had them
    std::vector<std::uint32_t> colourOf; // local vertex -> colours index + 1, or 0
    std::vector<glm::vec2> uvs;
    std::size_t faces = 0;
    std::vector<std::pair<std::size_t, std::string>> materialSwitches; // (face in chunk, name)
    std::vector<std::string> mtllibs;
    std::size_t points = 0, lines = 0, badFaces = 0;
    bool sawObjContent = false;

    // The face corners. A scan of millions of triangles has nothing but vertex indices, 4
    // bytes a corner: texture indices, relative flags and face sizes are stored only from the
    // first corner or face that needs them (before it, they are absent, absolute and 3).
    std::size_t cornerCount() const { return m_v.size(); }
    RawIndex corner(std::size_t i) const
    {
        RawIndex r;
        r.v = m_v[i];
        r.vt = m_hasVt ? m_vt[i] : -1;
        const std::uint8_t rel = m_hasRelative ? m_relative[i] : 0;
        r.vRelative = rel & 1u;
        r.vtRelative = rel & 2u;
        return r;
    }
    void addCorner(const RawIndex &r)
    {
        if (!m_hasVt && (r.vt != -1 || r.vtRelative)) {
            m_hasVt = true;
            m_vt.reserve(m_v.capacity());
            m_vt.assign(m_v.size(), -1);
        }
        if (!m_hasRelative && (r.vRelative || r.vtRelative)) {
            m_hasRelative = true;
            m_relative.reserve(m_v.capacity());
            m_relative.assign(m_v.size(), 0);
        }
        if (m_hasVt)
            m_vt.push_back(r.vt);
        if (m_hasRelative)
            m_relative.push_back(std::uint8_t((r.vRelative ? 1u : 0u) | (r.vtRelative ? 2u : 0u)));
        m_v.push_back(r.v);
    }
    void truncateCorners(std::size_t n)
    {
        m_v.resize(n);
        if (m_hasVt)
            m_vt.resize(n);
        if (m_hasRelative)
            m_relative.resize(n);
    }
    void reserveCorners(std::size_t n) { m_v.reserve(n); }
    void addFace(std::uint32_t n)
    {
        if (m_allTriangles && n != 3) {
            m_allTriangles = false;
            m_faceSizes.assign(faces, 3);
        }
        if (!m_allTriangles)
            m_faceSizes.push_back(n);
        ++faces;
    }
    std::uint32_t faceSize(std::size_t f) const { return m_allTriangles ? 3u : m_faceSizes[f]; }
    /// Indices of the triangles the faces become (n - 2 for a face of n corners).
    std::size_t triangleIndices() const
    {
        if (m_allTriangles)
            return 3 * faces;
        std::size_t n = 0;
        for (std::uint32_t size : m_faceSizes)
            n += 3 * (std::size_t(size) - 2);
        return n;
    }

private:
    std::vector<std::int32_t> m_v, m_vt;
    std::vector<std::uint8_t> m_relative; // bit 0: v, bit 1: vt
    std::vector<std::uint32_t> m_faceSizes;
    bool m_hasVt = false, m_hasRelative = false, m_allTriangles = true;
};

/// Counts the vertex, texture-coordinate and face lines of a chunk, so that its arrays are
/// allocated once at their final size (growing them by doubling costs more than parsing).
void reserveChunk(Sv text, Chunk &c)
{
    std::size_t v = 0, vt = 0, f = 0;
    for (std::size_t i = 0; i < text.size();) {
        while (i < text.size() && isSpace(text[i]))
            ++i;
        if (i + 1 < text.size()) {
            if (text[i] == 'v' && isSpace(text[i + 1]))
                ++v;
            else if (text[i] == 'v' && text[i + 1] == 't')
                ++vt;
            else if (text[i] == 'f' && isSpace(text[i + 1]))
                ++f;
        }
        const std::size_t nl = text.find('\n', i);
        i = nl == Sv::npos ? text.size() : nl + 1;
    }
    c.positions.reserve(v);
    c.uvs.reserve(vt);
    c.reserveCorners(3 * f);
}

void parseChunk(Sv text, Chunk &c)
{
    reserveChunk(text, c);
    while (!text.empty()) {
        Sv rest = nextLine(text);
        const Sv key = token(rest);
        if (key.empty() || key.front() == '#')
            continue;
        if (key == "v") {
            glm::vec3 p(0.0f);
            float col[3];
            int n = 0, m = 0;
            while (n < 3 && parseFloat(token(rest), p[n]))
                ++n;
            if (n < 3)
                p = glm::vec3(std::numeric_limits<float>::quiet_NaN()); // a broken vertex poisons its faces
            while (m < 3 && parseFloat(token(rest), col[m]))
                ++m;
            c.positions.push_back(p);
            if (m == 3) {
                c.colourOf.resize(c.positions.size(), 0);
                c.colours.emplace_back(col[0], col[1], col[2]);
                c.colourOf.back() = std::uint32_t(c.colours.size());
            }
            c.sawObjContent = true;
        } else if (key == "vt") {
            glm::vec2 uv(0.0f);
            for (int i = 0; i < 2; ++i)
                if (!parseFloat(token(rest), uv[i]))
                    uv[i] = 0.0f;
            c.uvs.push_back(uv);
        } else if (key == "f") {
            const std::size_t first = c.cornerCount();
            bool ok = true;
            for (Sv t = token(rest); !t.empty(); t = token(rest)) {
                RawIndex r;
                long long v = 0, vt = 0;
                const std::size_t s1 = t.find('/');
                ok &= parseInt(t.substr(0, s1), v) && v != 0;
                if (s1 != Sv::npos) {
                    const Sv after = t.substr(s1 + 1);
                    const Sv vts = after.substr(0, after.find('/'));
                    if (!vts.empty())
                        ok &= parseInt(vts, vt) && vt != 0;
                }
                // Negative indices count back from the last vertex read so far. Beyond 2^31 an
                // index cannot be valid (the mesh model holds 32-bit indices); it stays invalid.
                constexpr long long Limit = 0x7fffffffll;
                const long long av = v < 0 ? (long long)c.positions.size() + v : v - 1;
                const long long at = vt < 0 ? (long long)c.uvs.size() + vt : vt - 1;
                r.vRelative = v < 0;
                r.v = std::int32_t(std::clamp(av, -Limit, Limit));
                r.vtRelative = vt < 0;
                r.vt = std::int32_t(std::clamp(at, -Limit, Limit));
                c.addCorner(r);
            }
            const std::size_t n = c.cornerCount() - first;
            if (!ok || n < 3) {
                c.truncateCorners(first);
                if (ok && n == 2)
                    ++c.lines;
                else if (ok && n == 1)
                    ++c.points;
                else
                    ++c.badFaces;
                continue;
            }
            c.addFace(std::uint32_t(n));
            c.sawObjContent = true;
        } else if (key == "usemtl") {
            c.materialSwitches.emplace_back(c.faces, std::string(trim(rest)));
        } else if (key == "mtllib") {
            c.mtllibs.emplace_back(trim(rest));
        } else if (key == "l") {
            std::size_t n = 0;
            for (Sv t = token(rest); !t.empty(); t = token(rest))
                ++n;
            c.lines += n > 1 ? n - 1 : 0;
        } else if (key == "p") {
            for (Sv t = token(rest); !t.empty(); t = token(rest))
                ++c.points;
        }
    }
}

/// Splits a polygon into triangles: a fan when it is convex, ear clipping otherwise.
/// Ear tests one polygon may cost before the rest of it is fanned: ear clipping is quadratic
/// and worse, and 4 faces of 32,000 corners took over a minute. 2^26 tests is about 0.2 s.
constexpr std::size_t EarClipBudget = std::size_t(1) << 26;

/// Triangulates one polygon into @p out; returns false when it ran out of EarClipBudget and
/// fanned the rest (which may cover more than a concave polygon does).
bool triangulate(const std::vector<glm::vec3> &pos, const std::uint32_t *poly, std::size_t n, std::vector<std::uint32_t> &out)
{
    if (n == 3) {
        out.insert(out.end(), poly, poly + 3);
        return true;
    }
    // Newell's normal, then project onto the plane of its largest component.
    glm::dvec3 nrm(0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 a(pos[poly[i]]), b(pos[poly[(i + 1) % n]]);
        nrm += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
    }
    const glm::dvec3 an = glm::abs(nrm);
    const int d = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
    const int u = (d + 1) % 3, v = (d + 2) % 3;
    const double sgn = nrm[d] >= 0.0 ? 1.0 : -1.0;
    std::vector<glm::dvec2> p(n);
    for (std::size_t i = 0; i < n; ++i)
        p[i] = glm::dvec2(pos[poly[i]][u], pos[poly[i]][v]);
    auto cross = [&](std::size_t a, std::size_t b, std::size_t c) {
        return sgn * ((p[b].x - p[a].x) * (p[c].y - p[a].y) - (p[b].y - p[a].y) * (p[c].x - p[a].x));
    };
    bool convex = true;
    for (std::size_t i = 0; i < n && convex; ++i)
        convex = cross(i, (i + 1) % n, (i + 2) % n) >= 0.0;
    if (convex || !(an[d] > 0.0)) {
        for (std::size_t i = 1; i + 1 < n; ++i)
            out.insert(out.end(), {poly[0], poly[i], poly[i + 1]});
        return true;
    }
    std::vector<std::size_t> ring(n);
    for (std::size_t i = 0; i < n; ++i)
        ring[i] = i;
    // Only a vertex strictly inside blocks an ear. Polygons with holes come with a bridge:
    // vertices repeated at the same position, which must not block the ears they belong to.
    auto inside = [&](std::size_t a, std::size_t b, std::size_t c, std::size_t q) {
        if (p[q] == p[a] || p[q] == p[b] || p[q] == p[c])
            return false;
        return cross(a, b, q) > 0.0 && cross(b, c, q) > 0.0 && cross(c, a, q) > 0.0;
    };
    // Walk around the ring from the last ear: a vertex clipped makes its neighbours the next
    // candidates. A full round without an ear (self-intersecting) fans the rest rather than
    // losing it; so does running out of the budget.
    std::size_t work = 0, i = 0, sinceEar = 0;
    while (ring.size() > 3 && sinceEar < ring.size() && work < EarClipBudget) {
        i %= ring.size();
        const std::size_t a = ring[(i + ring.size() - 1) % ring.size()], b = ring[i], c = ring[(i + 1) % ring.size()];
        bool ear = cross(a, b, c) > 0.0;
        for (std::size_t k = 0; ear && k < ring.size(); ++k) {
            const std::size_t q = ring[k];
            ++work;
            if (q != a && q != b && q != c && inside(a, b, c, q))
                ear = false;
        }
        if (!ear) {
            ++i;
            ++sinceEar;
            continue;
        }
        out.insert(out.end(), {poly[a], poly[b], poly[c]});
        ring.erase(ring.begin() + std::ptrdiff_t(i));
        i = (i + ring.size() - 1) % ring.size();
        sinceEar = 0;
    }
    for (std::size_t k = 1; k + 1 < ring.size(); ++k)
        out.insert(out.end(), {poly[ring[0]], poly[ring[k]], poly[ring[k + 1]]});
    return work < EarClipBudget;
}

struct MtlMaterial
{
    glm::vec4 kd{1.0f};
    QByteArray texture; ///< the file name's bytes, as the MTL has them
};

/// The most of a material library that is read: real ones are kilobytes, and an mtllib may
/// name anything (/proc/self/pagemap, a sparse file of gigabytes).
constexpr qint64 MaxMtlBytes = qint64(64) << 20;
/// The most of a texture file read by its raw name (below): more than any image Qt decodes.
constexpr qint64 MaxRawImageBytes = qint64(1) << 30;

/// A file an OBJ or MTL names, relative to the OBJ's folder. Qt 6 takes file names as UTF-8:
/// a name that is not (Latin-1 or Windows-1252, as Windows tools write them) cannot be opened,
/// nor even listed, through Qt. So such a name is looked for as Latin-1 (stored in UTF-8 on disk,
/// as unzip and most copies leave it) and then under its own bytes, which only POSIX calls
/// reach (`raw`).
struct NamedFile
{
    QString path;   ///< a path Qt opens
    QByteArray raw; ///< or the bytes of one only POSIX calls open
    QString key;    ///< one per file however it is spelled (canonical path)
    bool outside = false; ///< it is there, but outside the mesh's folder: not to be read
    explicit operator bool() const { return !outside && (!path.isEmpty() || !raw.isEmpty()); }
};

/// Why a file an OBJ names is not read when it lies outside the mesh's folder, as glTF's are.
const char *const OutsideWhy = "outside the mesh's folder (an OBJ file's materials and textures are read only beside it or below)";

NamedFile findNamed(const QDir &dir, QByteArray name)
{
    name.replace('\\', '/');
    NamedFile f;
    const bool utf8 = QUtf8StringView(name).isValidUtf8();
    const QString asQt = dir.filePath(utf8 ? QString::fromUtf8(name) : QString::fromLatin1(name));
    if (QFileInfo(asQt).isFile()) {
        f.path = asQt;
        f.key = QFileInfo(asQt).canonicalFilePath();
        f.outside = !MeshImporter::liesWithin(dir, QFile::encodeName(f.key)); // (links followed: /etc/shadow was opened)
        return f;
    }
    if (utf8)
        return f;
    const QByteArray raw = QFile::encodeName(dir.absolutePath()) + '/' + name;
    struct stat st;
    if (::stat(raw.constData(), &st) != 0 || !S_ISREG(st.st_mode))
        return f;
    f.raw = raw;
    char resolved[PATH_MAX];
    const QByteArray real(::realpath(raw.constData(), resolved) ? resolved : raw.constData());
    f.key = QStringLiteral("raw:") + QString::fromLatin1(real.toHex());
    f.outside = !MeshImporter::liesWithin(dir, real);
    return f;
}

/// Up to @p max bytes of a regular file named by raw bytes; empty when it cannot be read.
QByteArray readRaw(const QByteArray &raw, qint64 max)
{
    const int fd = ::open(raw.constData(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return {};
    QByteArray out;
    struct stat st;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        out.resize(qsizetype(std::min<qint64>(max, qint64(st.st_size))));
        qsizetype got = 0;
        while (got < out.size()) {
            const ssize_t n = ::read(fd, out.data() + got, std::size_t(out.size() - got));
            if (n <= 0)
                break;
            got += n;
        }
        out.truncate(got);
    }
    ::close(fd);
    return out;
}

QByteArray readNamed(const NamedFile &f, qint64 max)
{
    if (!f.raw.isEmpty())
        return readRaw(f.raw, max);
    QFile file(f.path);
    return file.open(QIODevice::ReadOnly) ? file.read(max) : QByteArray();
}

void parseMtl(const QByteArray &data, QHash<QString, MtlMaterial> &out)
{
    Sv text(data.constData(), std::size_t(data.size()));
    skipByteOrderMark(text);
    MtlMaterial *cur = nullptr;
    while (!text.empty()) {
        Sv rest = nextLine(text);
        const Sv key = token(rest);
        if (key == "newmtl") {
            const Sv name = trim(rest);
            cur = &out[QString::fromUtf8(name.data(), qsizetype(name.size()))];
        } else if (!cur) {
            continue;
        } else if (key == "Kd") {
            for (int i = 0; i < 3; ++i) {
                float v = 1.0f;
                if (parseFloat(token(rest), v))
                    cur->kd[i] = std::clamp(v, 0.0f, 1.0f);
            }
        } else if (key == "d") {
            float v = 1.0f;
            if (parseFloat(token(rest), v))
                cur->kd.a = std::clamp(v, 0.0f, 1.0f);
        } else if (key == "Tr") {
            float v = 0.0f;
            if (parseFloat(token(rest), v))
                cur->kd.a = 1.0f - std::clamp(v, 0.0f, 1.0f);
        } else if (key == "map_Kd") {
            // Options come before the file name, which may hold spaces. The MTL specification's:
            // -blendu, -blendv, -clamp and -cc take on or off; -imfchan a channel (r g b m l z);
            // -type a word; -bm, -boost and -texres a number, -mm two, -o, -s and -t one to three.
            Sv r = trim(rest);
            while (!r.empty() && r.front() == '-') {
                const Sv opt = token(r);
                if (opt == "-blendu" || opt == "-blendv" || opt == "-clamp" || opt == "-cc" || opt == "-imfchan" || opt == "-type") {
                    token(r);
                } else {
                    const int args = (opt == "-s" || opt == "-o" || opt == "-t") ? 3 : (opt == "-mm" ? 2 : 1);
                    for (int i = 0; i < args; ++i) {
                        float dummy;
                        Sv probe = r;
                        if (!parseFloat(token(probe), dummy))
                            break;
                        r = probe;
                    }
                }
                r = trim(r);
            }
            cur->texture = QByteArray(r.data(), qsizetype(r.size()));
        }
    }
}

/// Chunks of about 4 MiB of @p all, cut at line ends.
std::vector<Sv> splitAtLines(Sv all)
{
    std::vector<Sv> pieces;
    const std::size_t target = std::size_t(4) << 20;
    for (std::size_t begin = 0; begin < all.size();) {
        std::size_t end = std::min(all.size(), begin + target);
        if (end < all.size()) {
            const std::size_t nl = all.find('\n', end);
            end = nl == Sv::npos ? all.size() : nl + 1;
        }
        pieces.push_back(all.substr(begin, end - begin));
        begin = end;
    }
    return pieces;
}

/// Parses the pieces in parallel. The file is read once: where it is @p mapped, each chunk's
/// pages leave the process once it is parsed, so that a big OBJ does not stay resident (from
/// the page cache) beside what was read from it.
std::vector<Chunk> parseChunks(const std::vector<Sv> &pieces, bool mapped)
{
    std::vector<Chunk> chunks(pieces.size());
    const std::uintptr_t page = std::uintptr_t(sysconf(_SC_PAGESIZE));
    tbb::parallel_for(std::size_t(0), pieces.size(), [&](std::size_t i) {
        parseChunk(pieces[i], chunks[i]);
        const std::uintptr_t begin = (std::uintptr_t(pieces[i].data()) + page - 1) & ~(page - 1);
        const std::uintptr_t end = (std::uintptr_t(pieces[i].data()) + pieces[i].size()) & ~(page - 1);
        if (mapped && end > begin)
            ::madvise(reinterpret_cast<void *>(begin), end - begin, MADV_DONTNEED);
    });
    return chunks;
}

/// What the chunks hold together.
struct ObjTotals
{
    bool content = false, anyColour = false;
    std::size_t positions = 0, uvs = 0, corners = 0, triangleIndices = 0;

    explicit ObjTotals(const std::vector<Chunk> &chunks)
    {
        for (const Chunk &c : chunks) {
            content |= c.sawObjContent;
            positions += c.positions.size();
            uvs += c.uvs.size();
            corners += c.cornerCount();
            triangleIndices += c.triangleIndices();
            anyColour |= !c.colours.empty();
        }
    }
};

/// Builds the mesh from the parsed chunks, in stages: the material libraries, the vertices,
/// then the faces (with their materials and textures, found on first use).
class ObjAssembler
{
public:
    ObjAssembler(const QString &path, const MeshImporter::Options &options, std::vector<Chunk> &chunks)
        : m_options(options), m_dir(QFileInfo(path).absoluteDir()), m_chunks(chunks), m_totals(chunks)
    {
        m_mesh.sourcePath() = path;
    }
    const ObjTotals &totals() const { return m_totals; }
    TriangleMesh &mesh() { return m_mesh; }

    /// Materials from every mtllib (a name with spaces: whole, else each word).
    void readLibraries()
    {
        QStringList seenLibs;
        for (const Chunk &c : m_chunks)
            for (const std::string &lib : c.mtllibs) {
                const QByteArray whole = QByteArray::fromStdString(lib);
                QList<QByteArray> candidates{whole};
                for (const QByteArray &part : whole.split(' '))
                    if (!part.isEmpty())
                        candidates << part;
                bool outside = false, found = false;
                for (const QByteArray &cand : candidates) {
                    const NamedFile f = named(cand);
                    outside = outside || f.outside;
                    found = found || bool(f);
                    if (!f || seenLibs.contains(f.key))
                        continue;
                    seenLibs << f.key;
                    parseMtl(readNamed(f, MaxMtlBytes), m_library);
                    if (cand == whole)
                        break;
                }
                if (!found) // (each library: a second one missing said nothing)
                    warn(outside ? QStringLiteral("material library '%1' is %2; using white").arg(QString::fromUtf8(whole), QLatin1String(OutsideWhy))
                                 : QStringLiteral("material library '%1' not found; using white").arg(QString::fromUtf8(whole)));
            }
        bool anyTexture = false;
        for (const Chunk &c : m_chunks)
            for (const auto &sw : c.materialSwitches)
                anyTexture |= m_library.value(QString::fromStdString(sw.second)).texture.size() > 0;
        m_useUvs = anyTexture && m_options.loadTextures && m_totals.uvs > 0;
    }

    /// Positions (and colours, and texture coordinates where a texture needs them) in file
    /// order. Each chunk's vertices go as soon as they are copied: only its faces are left.
    void copyVertices()
    {
        m_base.assign(m_chunks.size() + 1, {0, 0});
        for (std::size_t i = 0; i < m_chunks.size(); ++i)
            m_base[i + 1] = {m_base[i].first + m_chunks[i].positions.size(), m_base[i].second + m_chunks[i].uvs.size()};
        m_mesh.positions().reserve(m_totals.positions);
        if (m_totals.anyColour)
            m_colours.reserve(m_totals.positions);
        if (m_useUvs)
            m_uvs.reserve(m_totals.uvs);
        for (Chunk &c : m_chunks) {
            m_mesh.positions().insert(m_mesh.positions().end(), c.positions.begin(), c.positions.end());
            if (m_totals.anyColour)
                for (std::size_t i = 0; i < c.positions.size(); ++i) {
                    const std::uint32_t ci = i < c.colourOf.size() ? c.colourOf[i] : 0;
                    m_colours.push_back(ci ? glm::vec4(glm::clamp(c.colours[ci - 1], 0.0f, 1.0f), 1.0f) : glm::vec4(1.0f));
                }
            if (m_useUvs)
                m_uvs.insert(m_uvs.end(), c.uvs.begin(), c.uvs.end());
            std::vector<glm::vec3>().swap(c.positions);
            std::vector<glm::vec3>().swap(c.colours);
            std::vector<std::uint32_t>().swap(c.colourOf);
            std::vector<glm::vec2>().swap(c.uvs);
        }
    }

    /// The faces, triangulated, chunk by chunk; false when @p interrupter stopped it.
    bool addFaces(Interrupter &interrupter)
    {
        if (m_useUvs)
            m_remap.reserve(m_totals.corners);
        m_mesh.indices().reserve(m_totals.triangleIndices); // exact: a face of n corners gives n - 2 triangles
        m_material = materialFor(std::string());
        for (std::size_t ci = 0; ci < m_chunks.size(); ++ci) {
            if (interrupter.wasInterrupted(50 + int(40 * ci / m_chunks.size())))
                return false;
            addChunkFaces(ci);
            m_chunks[ci] = Chunk(); // its memory serves the voxelizer next
        }
        return true;
    }

    /// The vertex arrays the faces index, and the warnings for what was skipped.
    void finish()
    {
        if (m_useUvs) {
            m_mesh.positions() = std::move(m_remappedPos);
            m_mesh.uvs() = std::move(m_remappedUv);
            if (m_totals.anyColour)
                m_mesh.colours() = std::move(m_remappedColour);
        } else if (m_totals.anyColour) {
            m_mesh.colours() = std::move(m_colours);
        }
        if (m_badFaces)
            warn(QStringLiteral("%1 with invalid vertex indices %2 skipped")
                     .arg(countText(m_badFaces, QStringLiteral("face"), QStringLiteral("faces")), m_badFaces == 1 ? QStringLiteral("was") : QStringLiteral("were")));
        if (m_fannedPolygons)
            warn(QStringLiteral("%1 with too many corners to clip %2 split as fans (they may cover more than the polygon)")
                     .arg(countText(m_fannedPolygons, QStringLiteral("concave polygon"), QStringLiteral("concave polygons")),
                          m_fannedPolygons == 1 ? QStringLiteral("was") : QStringLiteral("were")));
    }

private:
    void warn(const QString &w) { m_mesh.report().warnings << w; }

    void addChunkFaces(std::size_t ci)
    {
        const Chunk &c = m_chunks[ci];
        ImportReport &report = m_mesh.report();
        report.droppedPoints += c.points;
        report.droppedLines += c.lines;
        m_badFaces += c.badFaces;
        std::size_t next = 0, sw = 0;
        for (std::size_t f = 0; f < c.faces; ++f) {
            while (sw < c.materialSwitches.size() && c.materialSwitches[sw].first == f)
                m_material = materialFor(c.materialSwitches[sw++].second);
            const std::uint32_t n = c.faceSize(f);
            const bool valid = resolveCorners(c, ci, next, n);
            next += n;
            if (!valid) {
                ++m_badFaces;
                continue;
            }
            const std::size_t before = m_mesh.indices().size();
            if (!triangulate(m_useUvs ? m_remappedPos : m_mesh.positions(), m_corner.data(), m_corner.size(), m_mesh.indices()))
                ++m_fannedPolygons;
            std::vector<std::uint32_t> &triangleMaterials = m_mesh.triangleMaterials(); // empty while all are material 0
            if (m_material != 0 && !m_perTriangleMaterials) {
                m_perTriangleMaterials = true;
                triangleMaterials.reserve(m_totals.triangleIndices / 3);
                triangleMaterials.assign(before / 3, 0);
            }
            if (m_perTriangleMaterials)
                triangleMaterials.resize(m_mesh.indices().size() / 3, m_material);
        }
        // A usemtl after the chunk's last face holds for the faces of the next chunks.
        while (sw < c.materialSwitches.size())
            m_material = materialFor(c.materialSwitches[sw++].second);
    }

    /// The @p n corners of chunk @p ci's face from corner @p first as final vertex indices
    /// (into m_corner): absolute, 0-based, and with texture coordinates, one vertex per
    /// (position, uv) pair. False for a face with a bad vertex index.
    bool resolveCorners(const Chunk &c, std::size_t ci, std::size_t first, std::uint32_t n)
    {
        m_corner.clear();
        for (std::uint32_t k = 0; k < n; ++k) {
            const RawIndex r = c.corner(first + k);
            const long long v = r.vRelative ? r.v + (long long)m_base[ci].first : r.v;
            if (v < 0 || std::size_t(v) >= m_totals.positions)
                return false;
            if (!m_useUvs) {
                m_corner.push_back(std::uint32_t(v));
                continue;
            }
            long long t = r.vtRelative ? r.vt + (long long)m_base[ci].second : r.vt;
            if (t < 0 || t >= (long long)m_totals.uvs)
                t = -1;
            const std::uint64_t key = (std::uint64_t(v) << 32) | std::uint64_t(t + 1);
            auto [it, inserted] = m_remap.try_emplace(key, std::uint32_t(m_remappedPos.size()));
            if (inserted) {
                m_remappedPos.push_back(m_mesh.positions()[std::size_t(v)]);
                m_remappedUv.push_back(t >= 0 ? m_uvs[std::size_t(t)] : glm::vec2(0.0f));
                if (m_totals.anyColour)
                    m_remappedColour.push_back(m_colours[std::size_t(v)]);
            }
            m_corner.push_back(it->second);
        }
        return true;
    }

    /// One Material per name used, in order of first use.
    std::uint32_t materialFor(const std::string &name)
    {
        const QString key = QString::fromStdString(name);
        auto it = m_materialIndex.find(key);
        if (it != m_materialIndex.end())
            return std::uint32_t(it.value());
        Material m;
        m.name = key;
        const auto lib = m_library.find(key);
        if (lib != m_library.end()) {
            m.baseColour = lib->kd;
            if (m_options.loadTextures && !lib->texture.isEmpty())
                m.texture = textureFor(lib->texture);
        } else if (!name.empty() && !m_library.isEmpty()) {
            warn(QStringLiteral("material '%1' is not defined; using white").arg(key));
        }
        m_mesh.materials().push_back(std::move(m));
        m_materialIndex.insert(key, int(m_mesh.materials().size()) - 1);
        return std::uint32_t(m_mesh.materials().size() - 1);
    }

    /// A file the OBJ or its library names, found as findNamed() finds it; outside the mesh's
    /// folder is no matter when the options allow any folder.
    NamedFile named(const QByteArray &name) const
    {
        NamedFile f = findNamed(m_dir, name);
        if (m_options.anyFolder)
            f.outside = false;
        return f;
    }

    /// The texture a material names, decoded once per file however the materials spell its
    /// name (t.png, ./t.png, sub/../t.png, a link to it): textures are keyed by their
    /// canonical path. -1 when it is missing or cannot be decoded (said once).
    int textureFor(const QByteArray &reference)
    {
        QByteArray rel = reference;
        rel.replace('\\', '/');
        NamedFile file = named(rel);
        const bool outside = file.outside;
        if (!file)
            file = named(rel.mid(rel.lastIndexOf('/') + 1)); // (beside the mesh: never outside)
        if (!file) {
            const QString said = QString::fromUtf8(reference); // for messages
            if (!m_missingTextures.contains(said)) {
                m_missingTextures.insert(said);
                warn(outside ? QStringLiteral("texture '%1' is %2; using the material colour").arg(said, QLatin1String(OutsideWhy))
                             : QStringLiteral("texture '%1' not found; using the material colour").arg(said));
            }
            return -1;
        }
        auto t = m_textureIndex.find(file.key);
        if (t != m_textureIndex.end())
            return t.value();
        int index = -1;
        const QString shown = file.raw.isEmpty() ? file.key : QString::fromUtf8(file.raw);
        Result<Texture> texture = file.raw.isEmpty() ? importmodule::loadImage(file.key, m_textureBudget)
                                                     : importmodule::loadImageData(readRaw(file.raw, MaxRawImageBytes), shown, m_textureBudget);
        if (!texture) {
            warn(QStringLiteral("texture '%1' is not used (%2); using the material colour").arg(shown, texture.error().message));
        } else {
            index = int(m_mesh.textures().size());
            m_mesh.textures().push_back(std::move(texture).value());
        }
        m_textureIndex.insert(file.key, index);
        return index;
    }

    const MeshImporter::Options &m_options;
    const QDir m_dir;
    std::vector<Chunk> &m_chunks;
    const ObjTotals m_totals;
    TriangleMesh m_mesh;
    QHash<QString, MtlMaterial> m_library;
    QHash<QString, int> m_materialIndex, m_textureIndex; // textures by canonical path
    QSet<QString> m_missingTextures;                      // names warned about once
    std::uint64_t m_textureBudget = MeshImporter::textureBudget(m_options); // what the textures may still take
    bool m_useUvs = false;
    std::vector<std::pair<std::size_t, std::size_t>> m_base; // each chunk's first (v, vt) in the file
    std::vector<glm::vec4> m_colours;
    std::vector<glm::vec2> m_uvs;
    std::vector<std::uint32_t> m_corner; // final vertex index per corner of the current face
    std::unordered_map<std::uint64_t, std::uint32_t> m_remap;
    std::vector<glm::vec3> m_remappedPos;
    std::vector<glm::vec2> m_remappedUv;
    std::vector<glm::vec4> m_remappedColour;
    std::uint32_t m_material = 0;
    bool m_perTriangleMaterials = false;
    std::size_t m_badFaces = 0, m_fannedPolygons = 0;
};

} // namespace

Result<TriangleMesh> loadObjFast(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter)
{
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, file.errorString()));
    const qint64 size = file.size();
    const uchar *mapped = file.map(0, size);
    QByteArray owned;
    if (!mapped) {
        owned = file.readAll();
        mapped = reinterpret_cast<const uchar *>(owned.constData());
    }
    Sv all(reinterpret_cast<const char *>(mapped), std::size_t(size));
    skipByteOrderMark(all);
    if (all.substr(0, 4096).find('\0') != Sv::npos) // only the start: the rest is read chunk by chunk
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: not a Wavefront OBJ file (binary data)").arg(path));
    std::vector<Chunk> chunks = parseChunks(splitAtLines(all), owned.isNull());
    if (interrupter.wasInterrupted(50))
        return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));

    ObjAssembler assembler(path, options, chunks);
    if (!assembler.totals().content)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: not a Wavefront OBJ file (no vertices or faces)").arg(path));
    if (assembler.totals().positions >= 0xffffffffull || assembler.totals().corners >= 0xffffffffull)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: too many vertices").arg(path));
    assembler.readLibraries();
    assembler.copyVertices();
    if (!assembler.addFaces(interrupter))
        return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));
    assembler.finish();
    return std::move(assembler.mesh());
}

} // namespace voxsmith
