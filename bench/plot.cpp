#include "plot.h"

#include <QSaveFile>

#include <algorithm>
#include <cmath>

namespace voxsmith::bench {

bool writeSvg(const QString &path, const QString &title, const QString &xLabel, const QString &yLabel,
              const std::vector<Series> &series)
{
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Series &s : series)
        for (auto [x, y] : s.points)
            if (x > 0 && y > 0)
                x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    if (x0 > x1)
        return false;
    // Whole decades on both axes.
    const double lx0 = std::floor(std::log10(x0)), lx1 = std::max(lx0 + 1, std::ceil(std::log10(x1)));
    const double ly0 = std::floor(std::log10(y0)), ly1 = std::max(ly0 + 1, std::ceil(std::log10(y1)));
    const double W = 760, H = 460, L = 70, R = 250, T = 40, B = 50;
    auto px = [&](double x) { return L + (std::log10(x) - lx0) / (lx1 - lx0) * (W - L - R); };
    auto py = [&](double y) { return H - B - (std::log10(y) - ly0) / (ly1 - ly0) * (H - T - B); };
    static const char *colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    QString s;
    s += QStringLiteral("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%1\" height=\"%2\" font-family=\"sans-serif\" font-size=\"12\">\n").arg(W).arg(H);
    s += QStringLiteral("<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n");
    s += QStringLiteral("<text x=\"%1\" y=\"22\" font-size=\"15\">%2</text>\n").arg(L).arg(title.toHtmlEscaped());
    for (double e = lx0; e <= lx1; ++e)
        s += QStringLiteral("<line x1=\"%1\" y1=\"%2\" x2=\"%1\" y2=\"%3\" stroke=\"#ddd\"/><text x=\"%1\" y=\"%4\" text-anchor=\"middle\">1e%5</text>\n")
                 .arg(px(std::pow(10, e))).arg(T).arg(H - B).arg(H - B + 16).arg(int(e));
    for (double e = ly0; e <= ly1; ++e)
        s += QStringLiteral("<line x1=\"%1\" y1=\"%2\" x2=\"%3\" y2=\"%2\" stroke=\"#ddd\"/><text x=\"%4\" y=\"%5\" text-anchor=\"end\">1e%6</text>\n")
                 .arg(L).arg(py(std::pow(10, e))).arg(W - R).arg(L - 6).arg(py(std::pow(10, e)) + 4).arg(int(e));
    s += QStringLiteral("<text x=\"%1\" y=\"%2\" text-anchor=\"middle\">%3</text>\n").arg((L + W - R) / 2).arg(H - 12).arg(xLabel.toHtmlEscaped());
    s += QStringLiteral("<text x=\"16\" y=\"%1\" transform=\"rotate(-90 16 %1)\" text-anchor=\"middle\">%2</text>\n").arg((T + H - B) / 2).arg(yLabel.toHtmlEscaped());
    for (std::size_t i = 0; i < series.size(); ++i) {
        auto pts = series[i].points;
        std::sort(pts.begin(), pts.end());
        const char *c = colours[i % 10];
        QString poly;
        for (auto [x, y] : pts)
            if (x > 0 && y > 0)
                poly += QStringLiteral("%1,%2 ").arg(px(x)).arg(py(y));
        s += QStringLiteral("<polyline fill=\"none\" stroke=\"%1\" stroke-width=\"2\" points=\"%2\"/>\n").arg(QLatin1String(c), poly);
        for (auto [x, y] : pts)
            if (x > 0 && y > 0)
                s += QStringLiteral("<circle cx=\"%1\" cy=\"%2\" r=\"3\" fill=\"%3\"/>\n").arg(px(x)).arg(py(y)).arg(QLatin1String(c));
        s += QStringLiteral("<rect x=\"%1\" y=\"%2\" width=\"12\" height=\"3\" fill=\"%3\"/><text x=\"%4\" y=\"%5\">%6</text>\n")
                 .arg(W - R + 15).arg(T + 16 * double(i) + 4).arg(QLatin1String(c)).arg(W - R + 32).arg(T + 16 * double(i) + 9)
                 .arg(series[i].name.toHtmlEscaped());
    }
    s += QStringLiteral("</svg>\n");
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        return false;
    f.write(s.toUtf8());
    return f.commit();
}

} // namespace voxsmith::bench
