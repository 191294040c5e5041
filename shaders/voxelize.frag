// One fragment = one triangle over one voxel column. Conservative modes test each voxel the
// triangle's plane can reach in the column with the separating-axis test (box grown by 1e-4
// voxel: ties go to "set", so the surface never gets a hole); "none" takes the voxel at the
// pixel centre's depth; thin takes the voxel(s) where the centre segment crosses. Colour and
// normal are accumulated from 4 x 4 sub-samples of the pixel, each into the voxel it lands in,
// with atomics: an integer weight and fixed-point sums, so that any number of fragments
// average correctly. Voxels that only a corner grazes keep a fallback colour.
layout(std430, binding = 1) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 3) coherent buffer Accumulators { uint acc[]; };
layout(std430, binding = 4) readonly buffer Uvs { vec2 uvs[]; };
layout(std430, binding = 5) readonly buffer Colours { vec4 colours[]; };

uniform int uBrickSize;
uniform ivec3 uValid;          // voxels of this brick inside the grid, per axis (unpermuted)
uniform int uThinAxis;
uniform vec4 uMaterialColour;  // linear RGBA
uniform int uHasTexture;
uniform int uHasUvs;
uniform int uHasColours;
uniform int uAccumulate;       // 1: colour or normals wanted
uniform int uNormals;
uniform sampler2D uTexture;    // sRGB texture: samples come back linear

flat in vec3 gA;
flat in vec3 gB;
flat in vec3 gC;
flat in vec4 gBox;
flat in int gAxis;
flat in int gDominant;
flat in int gDegenerate;
flat in uint gTriangle;

const float Eps = 1e-4;
const uint ColourScale = 1023u;
const uint MaxWeight = 400000u; // keeps the fixed-point sums below 2^32

// Accumulator layout (structure of arrays, V voxels each): hits, weight, r, g, b, a,
// fallback colour (packUnorm4x8), normal x, y, z (fixed point, signed).
uint voxelsPerBrick() { return uint(uBrickSize) * uint(uBrickSize) * uint(uBrickSize); }

bool separated(vec3 axis, vec3 v0, vec3 v1, vec3 v2, float h)
{
    const float p0 = dot(axis, v0), p1 = dot(axis, v1), p2 = dot(axis, v2);
    const float r = h * (abs(axis.x) + abs(axis.y) + abs(axis.z));
    return min(p0, min(p1, p2)) > r || max(p0, max(p1, p2)) < -r;
}

// Akenine-Moller's triangle/box overlap, box = unit voxel at lo, grown by Eps.
bool overlaps(vec3 lo)
{
    const float h = 0.5 + Eps;
    const vec3 c = lo + 0.5;
    const vec3 v0 = gA - c, v1 = gB - c, v2 = gC - c;
    if (any(greaterThan(min(v0, min(v1, v2)), vec3(h))) || any(lessThan(max(v0, max(v1, v2)), vec3(-h))))
        return false;
    const vec3 e0 = v1 - v0, e1 = v2 - v1, e2 = v0 - v2;
    if (separated(cross(e0, -e2), v0, v1, v2, h))
        return false;
    const vec3 e[3] = vec3[3](e0, e1, e2);
    for (int i = 0; i < 3; ++i) {
        if (separated(vec3(0.0, -e[i].z, e[i].y), v0, v1, v2, h)) return false;
        if (separated(vec3(e[i].z, 0.0, -e[i].x), v0, v1, v2, h)) return false;
        if (separated(vec3(-e[i].y, e[i].x, 0.0), v0, v1, v2, h)) return false;
    }
    return true;
}

// Permuted (u, v, depth) voxel to the brick's linear index, or -1 outside the valid part.
int voxelIndex(ivec3 q)
{
    ivec3 p = gAxis == 0 ? q.zxy : (gAxis == 1 ? q.yzx : q);
    if (any(lessThan(p, ivec3(0))) || any(greaterThanEqual(p, uValid)))
        return -1;
    return p.x + uBrickSize * (p.y + uBrickSize * p.z);
}

vec4 surfaceColour(float b1, float b2)
{
    vec4 c = uMaterialColour;
    const float b0 = 1.0 - b1 - b2;
    const uint i0 = indices[3u * gTriangle], i1 = indices[3u * gTriangle + 1u], i2 = indices[3u * gTriangle + 2u];
    if (uHasColours != 0)
        c *= colours[i0] * b0 + colours[i1] * b1 + colours[i2] * b2;
    if (uHasTexture != 0 && uHasUvs != 0) {
        const vec2 uv = uvs[i0] * b0 + uvs[i1] * b1 + uvs[i2] * b2;
        c *= textureLod(uTexture, vec2(uv.x, 1.0 - uv.y), 0.0);
    }
    return c;
}

// The triangle's colour at the point of its projection nearest the pixel's centre: for voxels
// that no sub-sample reaches.
vec4 fallbackColour(vec2 plo)
{
    const vec2 a2 = gA.xy, b2 = gB.xy, c2 = gC.xy;
    const float area = (b2.x - a2.x) * (c2.y - a2.y) - (b2.y - a2.y) * (c2.x - a2.x);
    const vec2 centre = clamp(plo + 0.5, gBox.xy, gBox.zw);
    float w1 = 1.0 / 3.0, w2 = 1.0 / 3.0;
    if (abs(area) > 0.0) {
        w1 = clamp(((centre.x - a2.x) * (c2.y - a2.y) - (centre.y - a2.y) * (c2.x - a2.x)) / area, 0.0, 1.0);
        w2 = clamp(((b2.x - a2.x) * (centre.y - a2.y) - (b2.y - a2.y) * (centre.x - a2.x)) / area, 0.0, 1.0 - w1);
    }
    return surfaceColour(w1, w2);
}

void main()
{
    const ivec2 pix = ivec2(floor(gl_FragCoord.xy));
    const vec2 plo = vec2(pix), phi = plo + 1.0;
    // Bounding-box clip: edge shifting overshoots at sharp corners.
    if (any(lessThan(phi + Eps, gBox.xy)) || any(greaterThan(plo - Eps, gBox.zw)))
        discard;

    const vec3 n = cross(gB - gA, gC - gA);
    const float triLo = min(gA.z, min(gB.z, gC.z)), triHi = max(gA.z, max(gB.z, gC.z));
    int k0, k1;
    if (gDegenerate != 0) {
        k0 = int(floor(triLo - Eps));
        k1 = int(floor(triHi + Eps));
    } else {
        // Depth of the plane over the pixel square: w = base - cu u - cv v.
        const float cu = n.x / n.z, cv = n.y / n.z;
        const float base = dot(n, gA) / n.z;
        const float w0 = base - cu * plo.x - cv * plo.y;
        const float lo = max(w0 - max(0.0, cu) - max(0.0, cv), triLo) - 2.0 * Eps;
        const float hi = min(w0 - min(0.0, cu) - min(0.0, cv), triHi) + 2.0 * Eps;
        k0 = int(ceil(lo)) - 1;
        k1 = int(floor(hi));
    }
    k0 = max(k0, 0);
    k1 = min(k1, uBrickSize - 1);

    // Which voxels of this column the triangle sets (at most 8 per fragment are tracked).
    const int MaxK = 8;
    int setIndex[MaxK];
    int first = k0, count = 0;
#if defined(VOXELS_THIN)
    {
        const vec2 centre = plo + 0.5;
        const float w = (dot(n, gA) - n.x * centre.x - n.y * centre.y) / n.z;
        const float fk = floor(w);
        first = int(fk) - 1;
        count = 3;
        for (int i = 0; i < 3; ++i) {
            setIndex[i] = -1;
            const float k = fk - 1.0 + float(i);
            const bool near = (i == 0 && w - fk <= Eps) || (i == 2 && fk + 1.0 - w <= Eps);
            if (i == 1 || (near && overlaps(vec3(plo, k))))
                setIndex[i] = voxelIndex(ivec3(pix, int(k)));
        }
    }
#elif defined(VOXELS_NONE)
    {
        const vec2 centre = plo + 0.5;
        const float w = (dot(n, gA) - n.x * centre.x - n.y * centre.y) / n.z;
        first = int(floor(w));
        count = 1;
        setIndex[0] = voxelIndex(ivec3(pix, first));
    }
#else
    count = min(k1 - k0 + 1, MaxK);
    for (int i = 0; i < count; ++i) {
        setIndex[i] = -1;
        const int k = k0 + i;
        if (overlaps(vec3(plo, float(k))))
            setIndex[i] = voxelIndex(ivec3(pix, k));
    }
    // A degenerate triangle deeper than MaxK voxels in one column: the rest, without colour.
    for (int k = k0 + MaxK; k <= k1; ++k)
        if (overlaps(vec3(plo, float(k)))) {
            const int idx = voxelIndex(ivec3(pix, k));
            if (idx >= 0)
                atomicAdd(acc[idx], 1u);
        }
#endif
    const uint V = voxelsPerBrick();
    bool any = false;
    for (int i = 0; i < count; ++i)
        if (setIndex[i] >= 0) {
            atomicAdd(acc[setIndex[i]], 1u);
            any = true;
        }
    if (!any || uAccumulate == 0)
        return;
    // Thin passes along the other two axes add voxels but not colour sums: each triangle's
    // colour is counted once, in the pass along its dominant axis. A voxel that only these
    // passes find still needs a colour (it was black): they leave the fallback colour, which
    // the compaction uses only where no sum arrived.
    if (uThinAxis >= 0 && uThinAxis != gDominant) {
        const uint fallback = packUnorm4x8(fallbackColour(plo)) | 1u;
        for (int i = 0; i < count; ++i)
            if (setIndex[i] >= 0)
                atomicExchange(acc[6u * V + uint(setIndex[i])], fallback);
        return;
    }

    // 4 x 4 sub-samples over the pixel, on the triangle's plane.
    vec4 csum[MaxK];
    uint nsum[MaxK];
    for (int i = 0; i < count; ++i) {
        csum[i] = vec4(0.0);
        nsum[i] = 0u;
    }
    const vec2 a2 = gA.xy, b2 = gB.xy, c2 = gC.xy;
    const float area = (b2.x - a2.x) * (c2.y - a2.y) - (b2.y - a2.y) * (c2.x - a2.x);
    if (gDegenerate == 0 && abs(area) > 0.0) {
        for (int sy = 0; sy < 4; ++sy)
            for (int sx = 0; sx < 4; ++sx) {
                const vec2 s = plo + (vec2(sx, sy) + 0.5) * 0.25;
                const float w1 = ((s.x - a2.x) * (c2.y - a2.y) - (s.y - a2.y) * (c2.x - a2.x)) / area;
                const float w2 = ((b2.x - a2.x) * (s.y - a2.y) - (b2.y - a2.y) * (s.x - a2.x)) / area;
                if (w1 < 0.0 || w2 < 0.0 || w1 + w2 > 1.0)
                    continue;
                const float depth = gA.z + w1 * (gB.z - gA.z) + w2 * (gC.z - gA.z);
                const int i = int(floor(depth)) - first;
                if (i < 0 || i >= count || setIndex[i] < 0)
                    continue;
                csum[i] += surfaceColour(w1, w2);
                nsum[i] += 1u;
            }
    }
    // Sub-samples stand for projected area; a surface's area is |n| / |n_depth| times more.
    const float slant = gDegenerate == 0 ? length(n) / max(abs(n.z), 1e-30) : 1.0;
    const uint unit = uint(round(4.0 * slant)); // 4 ... 7
    const vec3 faceNormal = length(n) > 0.0 ? normalize(n) : vec3(0.0);
    const vec3 worldNormal = gAxis == 0 ? faceNormal.zxy : (gAxis == 1 ? faceNormal.yzx : faceNormal);
    for (int i = 0; i < count; ++i) {
        const int idx = setIndex[i];
        if (idx < 0)
            continue;
        if (nsum[i] == 0u) {
            // Grazed: keep a colour of this triangle in case no sub-sample lands here.
            atomicExchange(acc[6u * V + uint(idx)], packUnorm4x8(fallbackColour(plo)) | 1u);
            if (uNormals != 0) {
                atomicAdd(acc[7u * V + uint(idx)], uint(int(round(worldNormal.x * 16.0))));
                atomicAdd(acc[8u * V + uint(idx)], uint(int(round(worldNormal.y * 16.0))));
                atomicAdd(acc[9u * V + uint(idx)], uint(int(round(worldNormal.z * 16.0))));
            }
            continue;
        }
        const uint w = nsum[i] * unit;
        const uint before = atomicAdd(acc[V + uint(idx)], w);
        if (before > MaxWeight) {
            atomicAdd(acc[V + uint(idx)], uint(-int(w)));
            continue;
        }
        const vec4 c = clamp(csum[i], vec4(0.0), vec4(float(nsum[i])));
        atomicAdd(acc[2u * V + uint(idx)], uint(c.r * float(ColourScale * unit) + 0.5));
        atomicAdd(acc[3u * V + uint(idx)], uint(c.g * float(ColourScale * unit) + 0.5));
        atomicAdd(acc[4u * V + uint(idx)], uint(c.b * float(ColourScale * unit) + 0.5));
        atomicAdd(acc[5u * V + uint(idx)], uint(c.a * float(ColourScale * unit) + 0.5));
        if (uNormals != 0) {
            const vec3 nw = worldNormal * float(w) * 64.0;
            atomicAdd(acc[7u * V + uint(idx)], uint(int(round(nw.x))));
            atomicAdd(acc[8u * V + uint(idx)], uint(int(round(nw.y))));
            atomicAdd(acc[9u * V + uint(idx)], uint(int(round(nw.z))));
        }
    }
}
