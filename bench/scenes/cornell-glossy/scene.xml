<?xml version="1.0" encoding="utf-8"?>
<!-- Glossy Cornell box (issue 16): the Bitterli box of ../../../shared/references/cornell-box with a GGX
     rough-conductor tall block (alpha 0.05) and floor (alpha 0.2): near-specular receivers where VPL
     methods meet their singularity. render_xml.py renders it with Cycles; see settings.md. -->
<!-- Bitterli Cornell box geometry (CC0, Benedikt Bitterli), y up; the light faces -y (one-sided). -->
<!-- No surface is seen or lit from its back side, so one-sided Mitsuba BSDFs equal Cycles' two-sided ones here. -->
<!-- max_depth 34 = Cycles max bounces 32 (Mitsuba depth counts the camera segment and the final light segment). -->
<scene version="0.6.0">
  <integrator type="path">
    <integer name="maxDepth" value="34"/>
  </integrator>
  <sensor type="perspective">
    <string name="fovAxis" value="x"/>
    <float name="fov" value="19.5"/>
    <float name="nearClip" value="0.01"/>
    <float name="farClip" value="10000"/>
    <transform name="toWorld">
      <lookat origin="0, 1, 6.8" target="0, 1, 0" up="0, 1, 0"/>
    </transform>
    <sampler type="independent">
      <integer name="sampleCount" value="8192"/>
    </sampler>
    <film type="hdrfilm">
      <integer name="width" value="128"/>
      <integer name="height" value="128"/>
      <rfilter type="box"/>
    </film>
  </sensor>
  <bsdf type="diffuse" id="white">
    <rgb name="reflectance" value="0.725, 0.71, 0.68"/>
  </bsdf>
  <bsdf type="diffuse" id="red">
    <rgb name="reflectance" value="0.63, 0.065, 0.05"/>
  </bsdf>
  <bsdf type="roughconductor" id="glossy-floor">
    <string name="distribution" value="ggx"/>
    <string name="material" value="none"/>
    <float name="alpha" value="0.2"/>
    <rgb name="specularReflectance" value="0.7, 0.7, 0.7"/>
  </bsdf>
  <bsdf type="roughconductor" id="glossy-block">
    <string name="distribution" value="ggx"/>
    <string name="material" value="none"/>
    <float name="alpha" value="0.05"/>
    <rgb name="specularReflectance" value="0.9, 0.85, 0.7"/>
  </bsdf>
  <bsdf type="diffuse" id="green">
    <rgb name="reflectance" value="0.14, 0.45, 0.091"/>
  </bsdf>
  <shape type="obj">
    <string name="filename" value="meshes/floor.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="glossy-floor"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/ceiling.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="white"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/backwall.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="white"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/leftwall.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="red"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/rightwall.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="green"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/shortbox.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="white"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/tallbox.obj"/>
    <boolean name="faceNormals" value="true"/>
    <ref id="glossy-block"/>
  </shape>
  <shape type="obj">
    <string name="filename" value="meshes/light.obj"/>
    <boolean name="faceNormals" value="true"/>
    <bsdf type="diffuse">
      <rgb name="reflectance" value="0, 0, 0"/>
    </bsdf>
    <emitter type="area">
      <rgb name="radiance" value="17, 12, 4"/>
    </emitter>
  </shape>
</scene>
