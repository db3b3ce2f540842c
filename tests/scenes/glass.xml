<!-- A glass sphere (dielectric, int_ior 1.5 / ext_ior 1.0) and a water-like slab (dielectric
     cube, int_ior 1.33) in front of a bitmap-textured back wall, on a checkerboard floor. Lit
     by a constant environment (every escaping path finds light, so no caustic noise) and a
     directional light (its caustics through glass are unreachable by both renderers; the
     shadows are sharp). Fresnel reflection, refraction (inverted wall texture), total internal
     reflection in the slab. Both float just above the floor: coplanar or touching faces would
     test ray-offset details, not semantics. fov_axis "larger" (= x on this landscape film). -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="46"/>
        <string name="fov_axis" value="larger"/>
        <transform name="to_world">
            <lookat origin="0, 1.4, 4" target="0, 0.7, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.9, 0.95, 1.0"/>
    </emitter>

    <emitter type="directional">
        <vector name="direction" value="-0.4, -1, -0.5"/>
        <rgb name="irradiance" value="1.5, 1.4, 1.2"/>
    </emitter>

    <!-- floor -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.8, 0.8, 0.8"/>
                <rgb name="color1" value="0.1, 0.1, 0.1"/>
                <transform name="to_uv">
                    <scale value="5"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- back wall with the letters texture -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.6, 1.2, 1"/>
            <translate value="0, 1.2, -1.5"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/letters.png"/>
            </texture>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-0.35, 0.67, 0.3"/>
        <float name="radius" value="0.65"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.35, 0.5, 0.12"/>
            <rotate y="1" angle="-25"/>
            <translate value="0.95, 0.52, 0.4"/>
        </transform>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.33"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
    </shape>
</scene>
