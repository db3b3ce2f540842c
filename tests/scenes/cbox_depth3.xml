<!-- Cornell box with max_depth 3 (direct light plus exactly one indirect bounce) and an early
     rr_depth 2, seen from an off-centre lookat with fov_axis x given explicitly. A wrong depth
     convention (off by one either way) changes the brightness of every indirectly lit area.
     Objects: a plastic sphere (specular highlight of the light) and a twosided cube. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>
    <default name="light" value="16, 12, 8"/>

    <integrator type="path">
        <integer name="max_depth" value="3"/>
        <integer name="rr_depth" value="2"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="38"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0.3, 1.15, 3.4" target="0, 0.95, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="80"/>
            <integer name="height" value="60"/>
        </film>
    </sensor>

    <include filename="include/cbox_room.xml"/>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.3" y="0.3"/>
            <rotate x="1" angle="90"/>
            <translate y="1.995"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="$light"/>
        </emitter>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.28, 0.28, 0.28"/>
            <rotate y="1" angle="-30"/>
            <translate value="0.4, 0.28, -0.35"/>
        </transform>
        <bsdf type="twosided">
            <ref id="green"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-0.35, 0.4, 0.1"/>
        <float name="radius" value="0.4"/>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.2, 0.25, 0.6"/>
            <float name="int_ior" value="1.5"/>
        </bsdf>
    </shape>
</scene>
