<scene version="3.0.0">
    <!-- A small studio: glass, rough gold and red plastic on a checkered floor, lit by a soft
         box and a dim ambient. Render: dynadog render scenes/studio.xml -o out.exr --png out.png -->
    <default name="spp" value="64"/>
    <default name="res_x" value="640"/>
    <default name="res_y" value="400"/>

    <integrator type="path">
        <integer name="max_depth" value="12"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="36"/>
        <transform name="to_world">
            <lookat origin="0, 2.0, 8.5" target="0, 0.6, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="$res_x"/>
            <integer name="height" value="$res_y"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
    </sensor>

    <!-- Soft box above, front right, pointing at the objects. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="1.2" y="0.8"/>
            <rotate x="1" angle="125"/>
            <rotate y="1" angle="35"/>
            <translate x="2.6" y="4.2" z="2.4"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="16, 15.2, 14"/>
        </emitter>
    </shape>
    <emitter type="constant">
        <rgb name="radiance" value="0.12, 0.13, 0.16"/>
    </emitter>

    <!-- Floor and backdrop. -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <scale value="8"/>
        </transform>
        <bsdf type="diffuse">
            <texture name="reflectance" type="checkerboard">
                <rgb name="color0" value="0.75, 0.75, 0.72"/>
                <rgb name="color1" value="0.35, 0.36, 0.38"/>
                <transform name="to_uv">
                    <scale value="8"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="8"/>
            <translate z="-3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.6, 0.65"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-1.5" y="0.7" z="0.3"/>
        <float name="radius" value="0.7"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.1" y="0.7" z="-0.5"/>
        <float name="radius" value="0.7"/>
        <bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.18"/>
            <rgb name="eta" value="0.143, 0.374, 1.442"/>
            <rgb name="k" value="3.983, 2.385, 1.603"/>
        </bsdf>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.5"/>
            <rotate y="1" angle="25"/>
            <translate x="1.6" y="0.5" z="0.5"/>
        </transform>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.7, 0.08, 0.06"/>
        </bsdf>
    </shape>
</scene>
