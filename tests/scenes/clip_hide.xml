<!-- hide_emitters true: the envmap background and the directly seen area light render black
     (the light's own diffuse BSDF still reflects), yet both show in the mirror (conductor)
     panel and light the scene. near_clip 2.2 slices the front of a sphere (its inside is
     black: back faces of a one-sided diffuse), far_clip 9 cuts the long floor along a straight
     line (clipping is by planes at z = near/far in camera space). fov_axis y. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
        <boolean name="hide_emitters" value="true"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <float name="near_clip" value="2.2"/>
        <float name="far_clip" value="9"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, 3.5" target="0, 0.6, -1" up="0, 1, 0"/>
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

    <emitter type="envmap">
        <string name="filename" value="assets/envmap.exr"/>
        <transform name="to_world">
            <rotate y="1" angle="-120"/>
        </transform>
    </emitter>

    <!-- long floor, cut by far_clip -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2.5, 20, 1"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.5, 0.45"/>
        </bsdf>
    </shape>

    <!-- visible (hidden) area light -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5, 0.3, 1"/>
            <rotate x="1" angle="30"/>
            <translate value="-1.2, 1.6, -1.5"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="6, 5, 4"/>
        </emitter>
    </shape>

    <!-- mirror panel facing the camera, angled to see the light and the sky -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.7, 0.6, 1"/>
            <rotate x="1" angle="-12"/>
            <rotate y="1" angle="-28"/>
            <translate value="1.0, 0.75, -2.2"/>
        </transform>
        <bsdf type="conductor">
            <rgb name="eta" value="1.66, 0.88, 0.52"/>
            <rgb name="k" value="9.2, 6.3, 4.8"/>
        </bsdf>
    </shape>

    <!-- sphere sliced by the near plane -->
    <shape type="sphere">
        <point name="center" value="-0.75, 0.35, 1.35"/>
        <float name="radius" value="0.4"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.3, 0.6, 0.8"/>
        </bsdf>
    </shape>
</scene>
