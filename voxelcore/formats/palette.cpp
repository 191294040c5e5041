#include "formats/palette.h"

#include "counttext.h"

#include "formats/voxformat.h"
#include "mesh/importmodule.h"

#include <QFile>
#include <QFileInfo>
#include <QRegularExpression>

#include <tbb/parallel_for.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace voxsmith {

glm::vec3 toOkLab(Rgba8 c)
{
    const auto &lut = srgb8ToLinearTable();
    const float r = lut[c.r], g = lut[c.g], b = lut[c.b];
    const float l = std::cbrt(0.4122214708f * r + 0.5363325363f * g + 0.0514459929f * b);
    const float m = std::cbrt(0.2119034982f * r + 0.6806995451f * g + 0.1073969566f * b);
    const float s = std::cbrt(0.0883024619f * r + 0.2817188376f * g + 0.6299787005f * b);
    return {0.2104542553f * l + 0.7936177850f * m - 0.0040720468f * s,
            1.9779984951f * l - 2.4285922050f * m + 0.4505937099f * s,
            0.0259040371f * l + 0.7827717662f * m - 0.8086757660f * s};
}

QString Palette::summary() const
{
    QString s = QStringLiteral("%1 from %2 distinct (%3)")
                    .arg(countText(colours.size(), QStringLiteral("colour"), QStringLiteral("colours")))
                    .arg(sourceColours)
                    .arg(method);
    if (!exact)
        s += QStringLiteral(": OKLab error per voxel mean %1, largest %2").arg(meanError, 0, 'f', 4).arg(maxError, 0, 'f', 4);
    return s;
}

namespace {

struct Histogram
{
    std::vector<std::uint32_t> colours; // packed RGB, alpha 0
    std::vector<std::uint64_t> counts;
};

Histogram histogram(const VoxelGrid &grid)
{
    std::unordered_map<std::uint32_t, std::uint64_t> counts;
    std::uint32_t last = 0xffffffffu;
    std::uint64_t *lastCount = nullptr;
    for (const auto &b : grid.blocks())
        b->forEachOn([&](int, const VoxelAttributes &a) {
            const std::uint32_t key = packRgba8(Rgba8{a.colour.r, a.colour.g, a.colour.b, 0});
            if (key != last) {
                lastCount = &counts[key];
                last = key;
            }
            ++*lastCount;
        });
    Histogram h;
    h.colours.reserve(counts.size());
    for (const auto &[c, n] : counts)
        h.colours.push_back(c);
    std::sort(h.colours.begin(), h.colours.end()); // deterministic order
    h.counts.reserve(h.colours.size());
    for (std::uint32_t c : h.colours)
        h.counts.push_back(counts[c]);
    return h;
}

std::size_t nearest(const std::vector<glm::vec3> &centres, const glm::vec3 &p, float *distance2 = nullptr)
{
    std::size_t best = 0;
    float bestD = std::numeric_limits<float>::max();
    for (std::size_t i = 0; i < centres.size(); ++i) {
        const glm::vec3 d = centres[i] - p;
        const float dd = glm::dot(d, d);
        if (dd < bestD) {
            bestD = dd;
            best = i;
        }
    }
    if (distance2)
        *distance2 = bestD;
    return best;
}

/// Maps every distinct colour to its nearest entry and measures the error.
void assign(Palette &p, const Histogram &h)
{
    std::vector<glm::vec3> lab(p.colours.size());
    for (std::size_t i = 0; i < lab.size(); ++i)
        lab[i] = toOkLab(p.colours[i]);
    std::vector<std::uint8_t> entry(h.colours.size());
    std::vector<float> error(h.colours.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, h.colours.size(), 256), [&](const tbb::blocked_range<std::size_t> &r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            float d2 = 0.0f;
            entry[i] = std::uint8_t(nearest(lab, toOkLab(unpackRgba8(h.colours[i])), &d2));
            error[i] = std::sqrt(d2);
        }
    });
    double sum = 0.0, total = 0.0;
    p.index.reserve(h.colours.size());
    for (std::size_t i = 0; i < h.colours.size(); ++i) {
        p.index.emplace(h.colours[i], entry[i]);
        sum += double(error[i]) * double(h.counts[i]);
        total += double(h.counts[i]);
        p.maxError = std::max(p.maxError, double(error[i]));
    }
    p.meanError = total > 0 ? sum / total : 0.0;
    p.sourceColours = h.colours.size();
}

} // namespace

Palette quantize(const VoxelGrid &grid, int size)
{
    const Histogram h = histogram(grid);
    Palette p;
    if (h.colours.size() <= std::size_t(size)) {
        for (std::uint32_t c : h.colours)
            p.colours.push_back(unpackRgba8(c | 0xff000000u));
        p.exact = true;
        p.method = QStringLiteral("exact");
        assign(p, h);
        return p;
    }
    // Bin to 5 bits a channel (finer while that leaves fewer than 8 colours per entry); each
    // bin is its voxels' mean in OKLab, weighted by count.
    std::vector<glm::vec3> points;
    std::vector<double> w;
    for (int bits = 5; bits <= 8; ++bits) {
        const int shift = 8 - bits;
        std::unordered_map<std::uint32_t, std::pair<glm::dvec3, double>> bins;
        for (std::size_t i = 0; i < h.colours.size(); ++i) {
            const Rgba8 c = unpackRgba8(h.colours[i]);
            const std::uint32_t bin = std::uint32_t(c.r >> shift) << 16 | std::uint32_t(c.g >> shift) << 8 | std::uint32_t(c.b >> shift);
            auto &[sum, weight] = bins[bin];
            sum += glm::dvec3(toOkLab(c)) * double(h.counts[i]);
            weight += double(h.counts[i]);
        }
        std::vector<std::uint32_t> keys;
        for (const auto &[key, value] : bins)
            keys.push_back(key);
        std::sort(keys.begin(), keys.end()); // deterministic
        points.clear(), w.clear();
        for (std::uint32_t key : keys) {
            const auto &[sum, weight] = bins[key];
            points.push_back(glm::vec3(sum / weight));
            w.push_back(weight);
        }
        if (points.size() >= 8 * std::size_t(size))
            break;
    }
    const std::size_t k = std::min<std::size_t>(std::size_t(size), points.size());
    // k-means++ seeding, weighted, with a fixed seed.
    std::mt19937_64 rng(0x5eed);
    std::vector<glm::vec3> centres;
    std::vector<double> d2(points.size(), std::numeric_limits<double>::max());
    centres.push_back(points[std::size_t(std::max_element(w.begin(), w.end()) - w.begin())]);
    while (centres.size() < k) {
        double total = 0.0;
        const glm::vec3 last = centres.back();
        for (std::size_t i = 0; i < points.size(); ++i) {
            const glm::vec3 d = points[i] - last;
            d2[i] = std::min(d2[i], double(glm::dot(d, d)));
            total += d2[i] * w[i];
        }
        if (total <= 0.0)
            break;
        double pick = std::uniform_real_distribution<double>(0.0, total)(rng);
        std::size_t chosen = points.size() - 1;
        for (std::size_t i = 0; i < points.size(); ++i) {
            pick -= d2[i] * w[i];
            if (pick <= 0.0) {
                chosen = i;
                break;
            }
        }
        centres.push_back(points[chosen]);
    }
    // Lloyd iterations.
    std::vector<std::uint32_t> label(points.size());
    for (int iteration = 0; iteration < 24; ++iteration) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 512), [&](const tbb::blocked_range<std::size_t> &r) {
            for (std::size_t i = r.begin(); i != r.end(); ++i)
                label[i] = std::uint32_t(nearest(centres, points[i]));
        });
        std::vector<glm::dvec3> s(centres.size(), glm::dvec3(0.0));
        std::vector<double> n(centres.size(), 0.0);
        for (std::size_t i = 0; i < points.size(); ++i) {
            s[label[i]] += glm::dvec3(points[i]) * w[i];
            n[label[i]] += w[i];
        }
        double moved = 0.0;
        for (std::size_t c = 0; c < centres.size(); ++c)
            if (n[c] > 0) {
                const glm::vec3 next(s[c] / n[c]);
                moved = std::max(moved, double(glm::length(next - centres[c])));
                centres[c] = next;
            }
        if (moved < 1e-4)
            break;
    }
    // Each centre becomes the real colour nearest to it, so no colour is invented.
    std::vector<glm::vec3> lab(h.colours.size());
    tbb::parallel_for(std::size_t(0), h.colours.size(), [&](std::size_t i) { lab[i] = toOkLab(unpackRgba8(h.colours[i])); });
    std::vector<std::uint32_t> owner(h.colours.size());
    std::vector<float> ownerD(h.colours.size());
    tbb::parallel_for(std::size_t(0), h.colours.size(), [&](std::size_t i) { owner[i] = std::uint32_t(nearest(centres, lab[i], &ownerD[i])); });
    std::vector<float> bestD(centres.size(), std::numeric_limits<float>::max());
    std::vector<std::uint32_t> best(centres.size(), 0);
    for (std::size_t i = 0; i < h.colours.size(); ++i)
        if (ownerD[i] < bestD[owner[i]]) {
            bestD[owner[i]] = ownerD[i];
            best[owner[i]] = h.colours[i];
        }
    for (std::size_t c = 0; c < centres.size(); ++c)
        if (bestD[c] < std::numeric_limits<float>::max())
            p.colours.push_back(unpackRgba8(best[c] | 0xff000000u));
    std::sort(p.colours.begin(), p.colours.end(), [](Rgba8 a, Rgba8 b) { return packRgba8(a) < packRgba8(b); });
    p.colours.erase(std::unique(p.colours.begin(), p.colours.end()), p.colours.end());
    p.method = QStringLiteral("k-means in OKLab");
    assign(p, h);
    return p;
}

Palette mapToPalette(const VoxelGrid &grid, const std::vector<Rgba8> &fixed, const QString &method)
{
    Palette p;
    p.colours = fixed;
    for (Rgba8 &c : p.colours)
        c.a = 255;
    p.method = method;
    assign(p, histogram(grid));
    p.exact = p.maxError == 0.0;
    return p;
}

Result<std::vector<Rgba8>> readPaletteFile(const QString &path, int maxColours)
{
    const QString ext = QFileInfo(path).suffix().toLower();
    std::vector<Rgba8> out;
    auto addUnique = [&](Rgba8 c) {
        c.a = 255;
        if (std::find(out.begin(), out.end(), c) == out.end())
            out.push_back(c);
    };
    if (!QFileInfo(path).isFile())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read the palette %1: no such file").arg(path));
    if (ext == QLatin1String("vox")) {
        Result<std::vector<Rgba8>> p = VoxFormat::readPalette(path);
        if (!p)
            return p.error();
        for (Rgba8 c : p.value())
            addUnique(c);
    } else if (ext == QLatin1String("png") || ext == QLatin1String("gif") || ext == QLatin1String("bmp")) {
        std::uint64_t budget = std::uint64_t(64) << 20; // (an image far past a palette's size is not decoded)
        const Result<Texture> image = importmodule::loadImage(path, budget);
        if (!image)
            return makeError(image.error().kind, QStringLiteral("cannot read the palette %1: %2").arg(path, image.error().message));
        const Texture &t = image.value();
        if (std::uint64_t(t.width()) * std::uint64_t(t.height()) > 65536)
            return makeError(Error::Kind::Input, QStringLiteral("cannot read the palette %1: a palette image has at most 65536 pixels, this one is %2 x %3")
                                                     .arg(path).arg(t.width()).arg(t.height()));
        for (int y = 0; y < t.height(); ++y)
            for (int x = 0; x < t.width(); ++x)
                addUnique(unpackRgba8(t.texels()[std::size_t(y) * std::size_t(t.width()) + std::size_t(x)]));
    } else {
        QFile f(path);
        if (f.size() > (1 << 20) || !f.open(QIODevice::ReadOnly))
            return makeError(Error::Kind::Input, QStringLiteral("cannot read the palette %1: %2").arg(path, f.size() > (1 << 20) ? QStringLiteral("it is over 1 MiB") : f.errorString()));
        static const QRegularExpression hex(QStringLiteral("^#?([0-9a-fA-F]{6})(?:[0-9a-fA-F]{2})?\\b"));
        static const QRegularExpression gimp(QStringLiteral("^\\s*(\\d{1,3})\\s+(\\d{1,3})\\s+(\\d{1,3})\\b"));
        int lineNo = 0;
        for (const QByteArray &raw : f.readAll().split('\n')) {
            ++lineNo;
            const QString line = QString::fromUtf8(raw).trimmed();
            if (line.isEmpty() || line.startsWith(QLatin1Char(';')) || line.startsWith(QLatin1String("//")) || line == QLatin1String("GIMP Palette")
                || line.startsWith(QLatin1String("Name:")) || line.startsWith(QLatin1String("Columns:")) || (line.startsWith(QLatin1Char('#')) && !hex.match(line).hasMatch()))
                continue;
            if (const auto m = hex.match(line); m.hasMatch()) {
                const uint v = m.captured(1).toUInt(nullptr, 16);
                addUnique(Rgba8{std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v), 255});
            } else if (const auto g = gimp.match(line); g.hasMatch() && g.captured(1).toInt() < 256 && g.captured(2).toInt() < 256 && g.captured(3).toInt() < 256) {
                addUnique(Rgba8{std::uint8_t(g.captured(1).toInt()), std::uint8_t(g.captured(2).toInt()), std::uint8_t(g.captured(3).toInt()), 255});
            } else {
                return makeError(Error::Kind::Input, QStringLiteral("cannot read the palette %1: line %2 is not a colour (#rrggbb or r g b)").arg(path).arg(lineNo));
            }
        }
    }
    if (out.empty())
        return makeError(Error::Kind::Input, QStringLiteral("the palette %1 has no colours").arg(path));
    if (int(out.size()) > maxColours)
        return makeError(Error::Kind::Input, QStringLiteral("the palette %1 has %2 colours; a .vox palette holds at most %3").arg(path).arg(out.size()).arg(maxColours));
    return out;
}

} // namespace voxsmith
