<!-- Directly visible emitters only (max_depth 1): the EXR envmap (scale, to_world rotated about
     two axes) seen through a wide diagonal fov, an area-lit disk facing the camera and a second
     emitting disk facing away (black: area lights are one-sided) in front of a non-emitting
     sphere (black at depth 1). Noise-free apart from antialiasing: any error in the envmap's
     lat-long mapping, rotation, texel centres or bilinear lookup, or in the diagonal fov,
     moves the pattern. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="120"/>
        <string name="fov_axis" value="diagonal"/>
        <transform name="to_world">
            <lookat origin="0, 0, 0" target="0.3, 0.25, -1" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="64"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/envmap.exr"/>
        <float name="scale" value="0.7"/>
        <transform name="to_world">
            <rotate y="1" angle="45"/>
            <rotate x="1" angle="15"/>
        </transform>
    </emitter>

    <!-- faces the camera: visible -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.35"/>
            <translate value="-0.9, -0.35, -3"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="3, 2.5, 1"/>
        </emitter>
    </shape>

    <!-- faces away from the camera: black silhouette -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.3"/>
            <rotate y="1" angle="180"/>
            <translate value="1.4, 0.1, -3"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="3, 3, 3"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" value="0.6, 1.5, -3.5"/>
        <float name="radius" value="0.5"/>
    </shape>
</scene>
