# The GLSL sources, compiled into voxelcore as Qt resources under :/shaders.
set(VOXSMITH_SHADERS
    compact.comp
    voxelize.frag
    voxelize.geom
    voxelize.vert
)
