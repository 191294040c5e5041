<?xml version="1.0" encoding="UTF-8"?>
<!-- File types that Voxsmith opens and that shared-mime-info does not define (Debian 12). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-openvdb">
    <comment>OpenVDB volume</comment>
    <generic-icon name="image-x-generic"/>
    <magic priority="60">
      <!-- OPENVDB_MAGIC, 0x56444220, as a little-endian 64-bit integer -->
      <match type="string" offset="0" value=" BDV\0\0\0\0"/>
    </magic>
    <glob pattern="*.vdb"/>
  </mime-type>
  <mime-type type="model/x-magicavoxel">
    <comment>MagicaVoxel model</comment>
    <generic-icon name="image-x-generic"/>
    <magic priority="60">
      <match type="string" offset="0" value="VOX "/>
    </magic>
    <glob pattern="*.vox"/>
  </mime-type>
  <mime-type type="model/x-binvox">
    <comment>binvox voxel model</comment>
    <generic-icon name="image-x-generic"/>
    <magic priority="60">
      <match type="string" offset="0" value="#binvox"/>
    </magic>
    <glob pattern="*.binvox"/>
  </mime-type>
  <mime-type type="model/x-ply">
    <comment>PLY polygon mesh</comment>
    <generic-icon name="image-x-generic"/>
    <magic priority="50">
      <match type="string" offset="0" value="ply\n"/>
      <match type="string" offset="0" value="ply\r\n"/>
    </magic>
    <glob pattern="*.ply"/>
  </mime-type>
  <mime-type type="model/vnd.collada+xml">
    <comment>COLLADA scene</comment>
    <sub-class-of type="application/xml"/>
    <generic-icon name="image-x-generic"/>
    <root-XML namespaceURI="http://www.collada.org/2005/11/COLLADASchema" localName="COLLADA"/>
    <root-XML namespaceURI="http://www.collada.org/2008/03/COLLADASchema" localName="COLLADA"/>
    <glob pattern="*.dae"/>
  </mime-type>
  <mime-type type="model/x-fbx">
    <comment>FBX scene</comment>
    <generic-icon name="image-x-generic"/>
    <magic priority="50">
      <match type="string" offset="0" value="Kaydara FBX Binary"/>
    </magic>
    <glob pattern="*.fbx"/>
  </mime-type>
  <mime-type type="model/x-geomview-off">
    <comment>Object File Format mesh</comment>
    <generic-icon name="image-x-generic"/>
    <glob pattern="*.off"/>
  </mime-type>
</mime-info>
