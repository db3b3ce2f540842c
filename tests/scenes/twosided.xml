<!-- One-sidedness: three pairs of panels, the top row facing the camera, the bottom row turned
     away (rotate y 180) so the camera sees their back faces. Left: plain diffuse (back face
     black). Middle: twosided with ONE nested diffuse (both faces alike). Right: twosided with
     TWO nested BSDFs (front diffuse yellow, back roughconductor). Also an emitting disk that
     faces away (black, but it still casts its light on the wall behind it). Lit by a point
     light near the camera and a dim constant environment; fov_axis x by default. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <transform name="to_world">
            <lookat origin="0, 0.2, 5" target="0, 0, 0" up="0, 1, 0"/>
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

    <emitter type="point">
        <point name="position" value="0.8, 1.5, 4"/>
        <rgb name="intensity" value="14, 14, 14"/>
    </emitter>
    <emitter type="constant">
        <rgb name="radiance" value="0.12, 0.12, 0.15"/>
    </emitter>

    <bsdf type="diffuse" id="plain">
        <rgb name="reflectance" value="0.85, 0.45, 0.2"/>
    </bsdf>
    <bsdf type="twosided" id="both_same">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.5, 0.85"/>
        </bsdf>
    </bsdf>
    <bsdf type="twosided" id="front_back">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.85, 0.8, 0.2"/>
        </bsdf>
        <bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.3"/>
            <rgb name="eta" value="0.2, 0.92, 1.1"/>
            <rgb name="k" value="3.9, 2.45, 2.14"/>
        </bsdf>
    </bsdf>

    <!-- back wall -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4, 3, 1"/>
            <translate z="-1.5"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.6"/>
        </bsdf>
    </shape>

    <!-- front-facing row -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="25"/>
            <translate value="-1.5, 0.75, 0"/>
        </transform>
        <ref id="plain"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="25"/>
            <translate value="0, 0.75, 0"/>
        </transform>
        <ref id="both_same"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="25"/>
            <translate value="1.5, 0.75, 0"/>
        </transform>
        <ref id="front_back"/>
    </shape>

    <!-- back-facing row -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="155"/>
            <translate value="-1.5, -0.7, 0"/>
        </transform>
        <ref id="plain"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="155"/>
            <translate value="0, -0.7, 0"/>
        </transform>
        <ref id="both_same"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.6"/>
            <rotate y="1" angle="155"/>
            <translate value="1.5, -0.7, 0"/>
        </transform>
        <ref id="front_back"/>
    </shape>

    <!-- emitting disk facing the wall (away from the camera) -->
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.25"/>
            <rotate y="1" angle="180"/>
            <translate value="0.75, 1.55, -0.6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="6, 4, 2"/>
        </emitter>
    </shape>
</scene>
