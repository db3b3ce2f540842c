<!-- Plastics under a square area light and a dim constant environment: smooth plastic with a
     bitmap-textured diffuse_reflectance on a sphere placed with to_world (rotate, uniform
     scale, translate: the sphere's uv parameterisation and orientation show), roughplastic
     beckmann (alpha 0.12) and roughplastic ggx (alpha 0.3, int_ior 1.6). Default fov_axis;
     default path integrator settings. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path"/>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 1.5, 3.8" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="72"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.2, 0.2, 0.25"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate x="1" angle="120"/>
            <translate value="0.6, 2.6, 1.6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="9, 9, 8"/>
        </emitter>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5, 0.45, 0.4"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <rotate y="1" angle="30"/>
            <scale value="0.55"/>
            <translate value="-0.95, 0.55, 0"/>
        </transform>
        <bsdf type="plastic">
            <texture type="bitmap" name="diffuse_reflectance">
                <string name="filename" value="assets/letters.png"/>
                <string name="filter_type" value="bilinear"/>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0.2, 0.55, -0.3"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="beckmann"/>
            <float name="alpha" value="0.12"/>
            <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.6"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="1.15, 0.45, 0.3"/>
        <float name="radius" value="0.45"/>
        <bsdf type="roughplastic">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.3"/>
            <float name="int_ior" value="1.6"/>
            <rgb name="diffuse_reflectance" value="0.7, 0.5, 0.1"/>
        </bsdf>
    </shape>
</scene>
