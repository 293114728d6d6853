<?xml version="1.0" encoding="utf-8"?>
<!-- Tungsten's volumetric-caustic example (a fog-filled box with a glass sphere lit by a tiny light),
     translated to Mitsuba 3 XML; see SOURCE.txt and TUNGSTEN_LICENSE.txt. -->
<scene version="3.0.0">
  <default name="spp" value="32"/>
  <default name="resx" value="1000"/>
  <default name="resy" value="563"/>
  <integrator type="volpath">
    <integer name="max_depth" value="7"/>
  </integrator>
  <sensor type="perspective">
    <string name="fov_axis" value="x"/>
    <float name="fov" value="35"/>
    <transform name="to_world">
      <lookat origin="-1.05697e-06, 1, 7" target="0, 1, 0" up="0, 1, 0"/>
    </transform>
    <sampler type="independent">
      <integer name="sample_count" value="$spp"/>
    </sampler>
    <film type="hdrfilm">
      <integer name="width" value="$resx"/>
      <integer name="height" value="$resy"/>
      <rfilter type="tent"/>
    </film>
  </sensor>
  <medium type="homogeneous" id="gas">
    <rgb name="sigma_t" value="1, 1, 1"/>
    <rgb name="albedo" value="1, 1, 1"/>
    <phase type="isotropic"/>
  </medium>
  <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf>
  <bsdf type="diffuse" id="green"><rgb name="reflectance" value="0.14, 0.45, 0.091"/></bsdf>
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.725, 0.71, 0.68"/></bsdf>
  <shape type="rectangle" id="floor">
    <transform name="to_world"><matrix value="1 0 0 0  0 0 1 0  0 1 0 0  0 0 0 1"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="rectangle" id="ceiling">
    <transform name="to_world"><matrix value="1 0 0 0  0 0 -1 2  0 1 0 0  0 0 0 1"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="rectangle" id="backWall">
    <transform name="to_world"><matrix value="1 0 0 0  0 1 0 1  0 0 1 -1  0 0 0 1"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="rectangle" id="frontWall">
    <transform name="to_world"><matrix value="1 0 0 0  0 1 0 1  0 0 1 1  0 0 0 1"/></transform>
    <bsdf type="null"/>
    <ref name="interior" id="gas"/>
  </shape>
  <shape type="rectangle" id="rightWall">
    <transform name="to_world"><matrix value="0 0 -1 1  1 0 0 1  0 1 0 0  0 0 0 1"/></transform>
    <ref id="green"/>
  </shape>
  <shape type="rectangle" id="leftWall">
    <transform name="to_world"><matrix value="0 0 1 -1  1 0 0 1  0 1 0 0  0 0 0 1"/></transform>
    <ref id="red"/>
  </shape>
  <shape type="sphere" id="Lens">
    <point name="center" x="-0.22827" y="1.2" z="0.152505"/>
    <float name="radius" value="0.3"/>
    <bsdf type="dielectric">
      <float name="int_ior" value="1.5"/>
      <float name="ext_ior" value="1"/>
    </bsdf>
    <ref name="exterior" id="gas"/>
  </shape>
  <shape type="rectangle" id="light">
    <transform name="to_world"><matrix value="0.0025 0 0 -0.005  0 0 -1 1.98  0 0.002 0 -0.03  0 0 0 1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <emitter type="area">
      <rgb name="radiance" value="541126.8, 381971.9, 127324.0"/>
    </emitter>
  </shape>
</scene>
