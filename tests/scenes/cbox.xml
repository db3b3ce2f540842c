<!-- Cornell box, unbounded path length (max_depth -1, rr_depth 5 default): global illumination
     with colour bleeding, a one-sided rectangle area light on the ceiling (its back faces the
     ceiling), a cube with to_world (scale, rotate, translate) and a sphere with center/radius.
     The room comes from <include>; BSDFs are <ref id>'d from it. fov_axis defaults to x; the
     gaussian reconstruction filter is the film default. $light is a <default> parameter. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>
    <default name="light" value="14, 11, 7.5"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="39"/>
        <transform name="to_world">
            <lookat origin="0, 1, 3.6" target="0, 1, 0" up="0, 1, 0"/>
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

    <include filename="include/cbox_room.xml"/>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.32" y="0.26"/>
            <rotate x="1" angle="90"/>
            <translate y="1.995"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="$light"/>
        </emitter>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.3, 0.6, 0.3"/>
            <rotate y="1" angle="22"/>
            <translate value="-0.38, 0.6, -0.3"/>
        </transform>
        <ref id="white"/>
    </shape>

    <shape type="sphere">
        <point name="center" value="0.42, 0.33, 0.25"/>
        <float name="radius" value="0.33"/>
        <ref id="white"/>
    </shape>
</scene>
