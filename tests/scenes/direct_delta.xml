<!-- Direct lighting only (max_depth 2) from the two delta lights: a point light (intensity,
     position; 1/r^2 falloff) and a directional light (irradiance, direction). Sharp shadows,
     no environment. Floor: checkerboard (color0/color1, rotated and scaled to_uv). Box
     reconstruction filter given explicitly; fov_axis y. Nearly noise-free apart from
     antialiasing, so intensity, falloff and texture-scale errors stand out. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="38"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0.6, 2.4, 4.2" target="0, 0.35, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="72"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="point">
        <point name="position" value="-1.2, 2.0, 0.8"/>
        <rgb name="intensity" value="6, 5, 3.5"/>
    </emitter>

    <emitter type="directional">
        <vector name="direction" value="0.6, -1, -0.35"/>
        <rgb name="irradiance" value="0.35, 0.5, 0.9"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.75, 0.72, 0.65"/>
                <rgb name="color1" value="0.15, 0.2, 0.35"/>
                <transform name="to_uv">
                    <scale value="3"/>
                    <rotate z="1" angle="25"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-0.35, 0.5, 0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.3, 0.2"/>
        </bsdf>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.3, 0.45, 0.3"/>
            <rotate y="1" angle="35"/>
            <translate value="0.75, 0.45, -0.3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.3, 0.7, 0.4"/>
        </bsdf>
    </shape>
</scene>
