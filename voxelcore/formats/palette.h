// Palettes for formats that index colours (.vox): a quantizer in OKLab and nearest-colour
// mapping, and palette files.
#pragma once

#include "error.h"
#include "grid/colour.h"
#include "grid/voxelgrid.h"

#include <QString>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace voxsmith {

/// @brief OKLab (Björn Ottosson, 2020) of an sRGB-encoded colour: a perceptual space where
/// Euclidean distance follows perceived difference (1.0 between black and white).
glm::vec3 toOkLab(Rgba8 c);

/// @brief A palette for a grid and where each of its colours goes.
struct Palette
{
    std::vector<Rgba8> colours;                   ///< at most the size asked for
    std::unordered_map<std::uint32_t, std::uint8_t> index; ///< packed RGB (alpha 0) -> entry
    bool exact = false;          ///< every colour of the grid is in the palette as it is
    std::size_t sourceColours = 0; ///< distinct colours in the grid
    double meanError = 0.0;      ///< OKLab distance per voxel, mean
    double maxError = 0.0;       ///< and largest
    QString method;              ///< "exact", "k-means in OKLab", "the palette in FILE"

    std::uint8_t entryOf(Rgba8 c) const { return index.at(packRgba8(Rgba8{c.r, c.g, c.b, 0})); }
    /// @brief One line for the user: "255 colours from 41234 distinct (k-means in OKLab): mean error 0.004, largest 0.03".
    QString summary() const;
};

/// @brief A palette of at most @p size colours for @p grid's voxels: the colours themselves
/// when there are that few, else k-means in OKLab (k-means++ seeding, weighted by voxel
/// count, on colours binned to 5 bits a channel; each voxel then maps to its nearest entry).
/// Deterministic. Alpha is ignored.
Palette quantize(const VoxelGrid &grid, int size);
/// @brief Maps @p grid's colours to the nearest (OKLab) of @p fixed.
Palette mapToPalette(const VoxelGrid &grid, const std::vector<Rgba8> &fixed, const QString &method);

/// @brief Reads a palette file: a MagicaVoxel .vox (its palette), an image (.png, .gif, .bmp:
/// each distinct pixel colour in reading order, as MagicaVoxel's 256 x 1 palette images are),
/// or text (.txt, .hex, .gpl: one colour a line, "#rrggbb", "rrggbb" or GIMP's "r g b name").
Result<std::vector<Rgba8>> readPaletteFile(const QString &path, int maxColours = 256);

} // namespace voxsmith
