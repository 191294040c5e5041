<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.voxsmith.Voxsmith</id>
  <metadata_license>CC0-1.0</metadata_license>
  <name>Voxsmith</name>
  <summary>Turn triangle meshes into voxels on the GPU, exactly</summary>
  <description>
    <p>Voxsmith voxelizes any mesh assimp reads (OBJ, PLY, STL, glTF, FBX, DAE and more) with
    the GPU rasterizer or an exact CPU reference, shows the result in slice and 3D views, lets
    you inspect every voxel's colour and normal, and exports OpenVDB files with density and
    colour grids that open in Blender and Houdini.</p>
  </description>
  <launchable type="desktop-id">org.voxsmith.Voxsmith.desktop</launchable>
  <provides>
    <binary>voxsmith</binary>
    <binary>voxsmith-cli</binary>
  </provides>
  <releases>
    <release version="0.1.0" date="2026-12-13"/>
  </releases>
</component>
