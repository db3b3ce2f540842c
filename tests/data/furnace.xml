<scene version="3.0.0">
    <!-- White furnace: an albedo-1 diffuse object under uniform unit radiance, unbounded
         depth. Every pixel must come out 1, whatever it sees. -->
    <default name="spp" value="64"/>
    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="40"/>
        <transform name="to_world">
            <lookat origin="0, 1, 6" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="36"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
    </sensor>
    <emitter type="constant">
        <rgb name="radiance" value="1, 1, 1"/>
    </emitter>
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="1, 1, 1"/>
    </bsdf>
    <shape type="sphere">
        <point name="center" x="-0.8" y="0" z="0"/>
        <float name="radius" value="0.9"/>
        <ref id="white"/>
    </shape>
    <!-- A concave shape too, so that light bounces many times. -->
    <shape type="cube">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="30"/>
            <translate x="1" y="0" z="0"/>
        </transform>
        <bsdf type="twosided">
            <ref id="white"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
            <scale value="3"/>
            <translate y="-0.9"/>
        </transform>
        <bsdf type="twosided">
            <ref id="white"/>
        </bsdf>
    </shape>
</scene>
