// Vertex pulling: triangle ids come from a per-brick list, positions from index space (double
// precision, so that a 4096 grid keeps 1e-4 voxel accuracy) moved to brick-local coordinates.
layout(std430, binding = 0) readonly buffer Positions { double positions[]; };
layout(std430, binding = 1) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 2) readonly buffer TriangleList { uint triangleList[]; };

uniform dvec3 uBrickOrigin;

out vec3 vLocal;
flat out uint vTriangle;

void main()
{
    const uint tri = triangleList[gl_VertexID / 3];
    const uint corner = uint(gl_VertexID % 3);
    const uint v = indices[3u * tri + corner];
    const dvec3 p = dvec3(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u]);
    vLocal = vec3(p - uBrickOrigin);
    vTriangle = tri;
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
}
