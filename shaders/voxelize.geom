// Projects each triangle along an axis onto the brick's B x B viewport. Conservative modes use
// the dominant axis (largest normal component: at most 3 voxels deep per pixel) and, for the
// software raster, enlarge the triangle by edge shifting (Hasselgren et al., GPU Gems 2 ch. 42):
// each edge moves out by the pixel's half diagonal, neighbouring edges are intersected, and
// the fragment shader clips to the triangle's bounding box. Degenerate triangles become their
// bounding box. The thin mode projects along the axis of the current pass with plain raster.
layout(triangles) in;
layout(triangle_strip, max_vertices = 4) out;

in vec3 vLocal[];
flat in uint vTriangle[];

uniform int uBrickSize;   // B: the viewport is B x B pixels, one per voxel column
uniform int uThinAxis;    // thin mode: projection axis of this pass; -1 otherwise
uniform float uGrow;      // half a pixel plus two steps of the rasterizer's sub-pixel grid

// Vertices permuted so that (x, y) are the projected axes and z the depth axis.
flat out vec3 gA;
flat out vec3 gB;
flat out vec3 gC;
flat out vec4 gBox;       // projected bounding box (min.xy, max.xy) in pixels
flat out int gAxis;       // projection axis (0, 1, 2)
flat out int gDominant;   // the triangle's dominant axis
flat out int gDegenerate; // 1: no usable plane (a segment or a point)
flat out uint gTriangle;

vec3 permute(vec3 p, int d)
{
    return d == 0 ? p.yzx : (d == 1 ? p.zxy : p);
}

void emit(vec2 p)
{
    gl_Position = vec4(p / float(uBrickSize) * 2.0 - 1.0, 0.0, 1.0);
    EmitVertex();
}

void main()
{
    const vec3 n = cross(vLocal[1] - vLocal[0], vLocal[2] - vLocal[0]);
    const vec3 an = abs(n);
    const int dominant = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
    const vec3 e0 = vLocal[1] - vLocal[0], e1 = vLocal[2] - vLocal[1], e2 = vLocal[0] - vLocal[2];
    const float emax2 = max(dot(e0, e0), max(dot(e1, e1), dot(e2, e2)));
    const bool degenerate = !(an[dominant] > 1e-7 * emax2);
    int axis = dominant;
    if (uThinAxis >= 0) {
        axis = uThinAxis;
        if (n[axis] == 0.0)
            return; // parallel to this axis: its centre segments cannot cross it
    } else if (degenerate) {
        // A segment projects best along the axis of its smallest extent.
        const vec3 ext = max(vLocal[0], max(vLocal[1], vLocal[2])) - min(vLocal[0], min(vLocal[1], vLocal[2]));
        axis = ext.x <= ext.y && ext.x <= ext.z ? 0 : (ext.y <= ext.z ? 1 : 2);
    }
    gA = permute(vLocal[0], axis);
    gB = permute(vLocal[1], axis);
    gC = permute(vLocal[2], axis);
    gAxis = axis;
    gDominant = dominant;
    gDegenerate = degenerate ? 1 : 0;
    gTriangle = vTriangle[0];
    const vec2 lo = min(gA.xy, min(gB.xy, gC.xy)), hi = max(gA.xy, max(gB.xy, gC.xy));
    gBox = vec4(lo, hi);

#if defined(RASTER_SOFTWARE)
    // Half a pixel plus a margin larger than the rasterizer's vertex snapping, so that
    // pixels touched exactly (or within the snapping) still get a fragment.
    const float grow = uGrow;
    vec2 p[3] = vec2[3](gA.xy, gB.xy, gC.xy);
    float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[1].y - p[0].y) * (p[2].x - p[0].x);
    bool box = degenerate || abs(area) < 1e-6;
    vec2 q[3];
    if (!box) {
        if (area < 0.0) {
            const vec2 t = p[1];
            p[1] = p[2];
            p[2] = t;
        }
        // Edge lines a x + b y + c = 0 with the inside on the positive side, shifted outwards.
        vec3 line[3];
        for (int i = 0; i < 3; ++i) {
            const vec2 s = p[i], t = p[(i + 1) % 3];
            const vec2 nrm = vec2(s.y - t.y, t.x - s.x); // inward normal for counter-clockwise order
            line[i] = vec3(nrm, -dot(nrm, s) + grow * (abs(nrm.x) + abs(nrm.y)));
        }
        for (int i = 0; i < 3; ++i) {
            const vec3 h = cross(line[(i + 2) % 3], line[i]);
            if (abs(h.z) < 1e-12) {
                box = true;
                break;
            }
            q[i] = h.xy / h.z;
        }
    }
    if (box) {
        emit(vec2(lo.x - grow, lo.y - grow));
        emit(vec2(hi.x + grow, lo.y - grow));
        emit(vec2(lo.x - grow, hi.y + grow));
        emit(vec2(hi.x + grow, hi.y + grow));
    } else {
        emit(q[0]);
        emit(q[1]);
        emit(q[2]);
    }
#elif defined(RASTER_HARDWARE)
    if (uThinAxis < 0 && degenerate) {
        // Conservative hardware raster may drop zero-area triangles; their bounding box,
        // grown by half a pixel, keeps points and segments.
        const float grow = uGrow;
        emit(vec2(lo.x - grow, lo.y - grow));
        emit(vec2(hi.x + grow, lo.y - grow));
        emit(vec2(lo.x - grow, hi.y + grow));
        emit(vec2(hi.x + grow, hi.y + grow));
    } else {
        emit(gA.xy);
        emit(gB.xy);
        emit(gC.xy);
    }
#else
    // Plain raster (the "none" mode and thin passes): what the rasterizer covers, no more.
    if (uThinAxis < 0 && degenerate)
        return;
    emit(gA.xy);
    emit(gB.xy);
    emit(gC.xy);
#endif
    EndPrimitive();
}
