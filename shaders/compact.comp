// Turns a brick's accumulators into one record per occupied voxel, grouped by 8^3 block (one
// work group per block, records of a block contiguous), and zeroes the accumulators for the
// next brick. Record: (x | y << 10 | z << 20 brick-local, hits, sRGB RGBA8, octahedral normal).
layout(local_size_x = 512) in;

layout(std430, binding = 3) coherent buffer Accumulators { uint acc[]; };
layout(std430, binding = 6) buffer Records { uint recordCount; uint pad0; uint pad1; uint pad2; uvec4 records[]; };

uniform int uBrickSize;
uniform int uWords;      // accumulator arrays in use: 1 (occupancy), 7 (colour), 10 (colour + normals)
uniform int uColour;
uniform int uNormals;
uniform uint uCapacity;

shared uint sCount;
shared uint sBase;

float srgb(float c)
{
    return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

uint encodeNormal(vec3 n)
{
    const float l1 = abs(n.x) + abs(n.y) + abs(n.z);
    if (!(l1 > 0.0))
        return 0x80008000u;
    vec2 p = n.xy / l1;
    if (n.z < 0.0)
        p = (1.0 - abs(p.yx)) * vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
    const ivec2 q = ivec2(round(clamp(p, -1.0, 1.0) * 32767.0));
    return (uint(q.x) & 0xffffu) | ((uint(q.y) & 0xffffu) << 16);
}

void main()
{
    if (gl_LocalInvocationIndex == 0u)
        sCount = 0u;
    barrier();
    const uint l = gl_LocalInvocationIndex; // OpenVDB leaf order: x << 6 | y << 3 | z
    const uvec3 p = gl_WorkGroupID * 8u + uvec3(l >> 6, (l >> 3) & 7u, l & 7u);
    const uint B = uint(uBrickSize);
    const uint V = B * B * B;
    const uint idx = p.x + B * (p.y + B * p.z);
    const uint hits = acc[idx];
    uint rank = 0u;
    if (hits > 0u)
        rank = atomicAdd(sCount, 1u);
    barrier();
    if (gl_LocalInvocationIndex == 0u)
        sBase = sCount > 0u ? atomicAdd(recordCount, sCount) : 0u;
    barrier();
    if (hits == 0u)
        return;
    uint colour = 0xffffffffu, normal = 0x80008000u;
    if (uColour != 0) {
        const uint w = acc[V + idx];
        vec4 c;
        if (w > 0u)
            c = vec4(acc[2u * V + idx], acc[3u * V + idx], acc[4u * V + idx], acc[5u * V + idx]) / (float(w) * 1023.0);
        else
            c = unpackUnorm4x8(acc[6u * V + idx]);
        c = clamp(c, 0.0, 1.0);
        const uvec4 q = uvec4(round(vec4(srgb(c.r), srgb(c.g), srgb(c.b), c.a) * 255.0));
        colour = q.r | (q.g << 8) | (q.b << 16) | (q.a << 24);
    }
    if (uNormals != 0)
        normal = encodeNormal(vec3(int(acc[7u * V + idx]), int(acc[8u * V + idx]), int(acc[9u * V + idx])));
    const uint slot = sBase + rank;
    if (slot < uCapacity)
        records[slot] = uvec4(p.x | (p.y << 10) | (p.z << 20), hits, colour, normal);
    for (int wd = 0; wd < uWords; ++wd)
        acc[uint(wd) * V + idx] = 0u;
}
